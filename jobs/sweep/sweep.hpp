// Parameter sweeps over any job kind: the request {kind, base, axes, mode, collect, ...}, its
// expansion into points, one normalised child spec per point, and the collected table.
// No SQL, no HTTP (point validation runs on a ThreadTeam). The store keeps the definition and the
// children; the service glues them; api/ and the CLI only translate.
//
// Modes: grid = Cartesian product of the axes (first axis slowest), zip = the i-th value of every
// axis, sample = `samples` points drawn over the axes (Latin hypercube, uniform random,
// scrambled Sobol' or a Saltelli A/B/AB_i design; seeded, with platform-independent generators so
// a seed gives the same points everywhere). A sample axis is a range, a values list or a
// distribution (engine/stats/distribution.hpp) mapped from the unit cube by its inverse CDF.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/common/named_enum.hpp"
#include "engine/stats/distribution.hpp"
#include "jobs/core/job_state.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/core/problem.hpp"
#include "jobs/store/sweep_progress.hpp"

namespace cablessail::jobs {

// The one place for the sweep size limit's default (`--max-sweep-points`).
constexpr int kDefaultMaxSweepPoints = 100000;
// How many point errors one 422 lists (the detail says how many points failed in all).
constexpr int kMaxReportedPointErrors = 20;

enum class SweepMode { kGrid, kZip, kSample };
inline constexpr engine::NamedEnum<SweepMode, 3> kSweepModeNames({{
    {SweepMode::kGrid, "grid"},
    {SweepMode::kZip, "zip"},
    {SweepMode::kSample, "sample"},
}});
static_assert(kSweepModeNames.IsDense(), "every SweepMode named, in declaration order");

// saltelli: `samples` base samples, each (axes + 2) points A, B, AB_1..AB_d in that order
// (engine/stats/sequences.hpp), for Sobol' sensitivity indices.
enum class Sampling { kLatinHypercube, kUniformRandom, kSobol, kSaltelli };
inline constexpr engine::NamedEnum<Sampling, 4> kSamplingNames({{
    {Sampling::kLatinHypercube, "latin_hypercube"},
    {Sampling::kUniformRandom, "uniform_random"},
    {Sampling::kSobol, "sobol"},
    {Sampling::kSaltelli, "saltelli"},
}});
static_assert(kSamplingNames.IsDense(), "every Sampling named, in declaration order");

struct AxisRange {
  double from = 0.0, to = 0.0;
  int points = 0;                   // grid/zip: values made from the range; sample: unused
  std::string spacing = "uniform";  // uniform | chebyshev | log (sample: uniform | log)
};

struct SweepAxis {
  std::string path;                // JSON pointer into the spec
  std::vector<json> values;        // grid/zip: every value (a range is expanded into these)
  std::optional<AxisRange> range;  // as given; sample mode draws from it
  // sample mode only: the value's distribution (relative_sd already turned into sd)
  std::optional<engine::stats::Distribution> distribution;
};

// What a sweep is: stored (as JSON) with the sweep and enough to expand it again.
struct SweepDefinition {
  std::string kind;
  json base = json::object();  // the spec as sent; each child is base + its point, normalised
  std::vector<SweepAxis> axes;
  SweepMode mode = SweepMode::kGrid;
  Sampling sampling = Sampling::kLatinHypercube;
  std::uint64_t seed = 1;
  // sample mode: one entry per submit/extend, in order (saltelli: base samples, each axes + 2
  // points)
  std::vector<int> sample_batches;
  // grid mode: blocks of the product, one per submit/extend; each names a [begin, end) slice of
  // every axis' values, so extending an axis adds only the new combinations and old indices stay.
  std::vector<std::vector<std::pair<int, int>>> grid_blocks;
  std::vector<std::pair<std::string, std::string>> collect;  // column → pointer into the result
  std::optional<std::string> name;
  std::vector<std::string> tags;
  std::optional<int> max_parallel;
  bool reuse = true;  // "if_succeeded"

  int PointCount() const;
  // Points per sample (axes + 2 for a Saltelli design, else 1).
  int PointsPerSample() const;
  json ToJson() const;
  static SweepDefinition FromJson(const json& j);
};

// One point of a sweep, ready to store: its index, the axis values and the normalised child.
struct SweepChild {
  int index = 0;
  json values = json::array();  // one per axis, in axis order
  std::string spec;             // canonical JSON of the normalised spec
  std::string spec_hash;
  double work = 0.0;  // share of the per-job work budget (JobWork; --max-sweep-work sums it)
};

struct PreparedSweep {
  SweepDefinition definition;
  std::vector<SweepChild> children;  // new points only (all of them on create)
  std::string request_hash;          // for Idempotency-Key
  double timeout_s = 0.0;            // the kind's default per child
};

struct SweepLimits {
  int max_points = kDefaultMaxSweepPoints;
};

// Parses and validates a sweep request, expands every point and normalises every child spec; a
// bad point is a 422 naming the point index and the field (the axis value or the base field).
std::variant<PreparedSweep, Problem> ParseSweepRequest(const json& body, const KindRegistry& kinds,
                                                       const SweepLimits& limits);

// Extends a stored sweep: {"axes": [{"path", "values" | "range"}]} appends values to axes (grid:
// the new combinations; zip: every axis, equal counts), {"samples": n} draws n more points. The
// returned children are the new points only, indexed after the existing ones.
std::variant<PreparedSweep, Problem> ExtendSweep(const SweepDefinition& current, const json& body,
                                                 const KindRegistry& kinds,
                                                 const SweepLimits& limits);

// The axis values (a JSON array, one per axis) of every point of `definition`, in index order.
std::vector<json> ExpandPoints(const SweepDefinition& definition);

// The collected values of one result: one per collect column, null where the pointer is absent.
json CollectValues(const json& result,
                   const std::vector<std::pair<std::string, std::string>>& cols);

// A sweep table row as stored: point and collected are JSON array texts (collected may be absent).
struct SweepRow {
  int index = 0;
  std::string point;
  JobState state = JobState::kQueued;
  std::string job_id;
  std::optional<std::string> collected, reason;
};
// {"columns": [...], "rows": [[...], ...]} with columns index, <axis paths>, <collect names>,
// state, reason, job_id.
std::string SweepTableJson(const SweepDefinition& definition, const std::vector<SweepRow>& rows);
// The same as RFC 4180 CSV with a header line.
std::string SweepTableCsv(const SweepDefinition& definition, const std::vector<SweepRow>& rows);

// Does the JSON Schema `schema` describe a value at `pointer` (through properties, items,
// prefixItems, additionalProperties, $ref, oneOf/anyOf/allOf)?
bool SchemaHasPath(const json& schema, const std::string& pointer);
// Is a value at `pointer` a JSON Schema "number" (in some branch)? Distributions need one.
bool SchemaPathIsNumber(const json& schema, const std::string& pointer);

std::string_view SweepModeName(SweepMode mode);

// A sweep's state from its children, named as job states are: queued (none started), running,
// cancelled (cancel asked and nothing live), failed (finished with failed or cancelled children),
// succeeded (all succeeded).
std::string SweepState(const SweepProgress& p, bool cancel_requested);
// Fraction done (running children count by their progress).
double SweepFraction(const SweepProgress& p);
// Seconds to go from the measured mean child time and the parallelism; nullopt before any
// child has finished, 0 when nothing is left.
std::optional<double> SweepEtaSeconds(const SweepProgress& p, int parallel);

}  // namespace cablessail::jobs

namespace cablessail::jobs {

// Runs every child of `prepared` in this process on `threads` threads (jobs/sweep/sweep_local.cpp),
// as `cablessail run` does for a sweep request: the same kind Run() as a worker, the same table.
// `progress` gets (done, total) after each child.
std::vector<SweepRow> RunSweepLocally(const PreparedSweep& prepared, const KindRegistry& kinds,
                                      int threads,
                                      const std::function<void(int, int)>& progress = {});

}  // namespace cablessail::jobs
