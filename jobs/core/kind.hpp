// A job kind is one class, one registration line (jobs/kinds/all_kinds.cpp) and two schema files
// (schemas/<kind>.spec.json, schemas/<kind>.result.json). After Drake's SolverBase: the public
// Normalize()/Run() validate, time, catch and report; a kind implements only the Do* parts.
// JSON ↔ engine structs live in the kind, never in engine/.
#pragma once

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/sail/mission.hpp"
#include "jobs/core/problem.hpp"
#include "jobs/core/schema.hpp"

namespace cablessail::jobs {

// Stored results a job may take instead of computing a spec again (implemented by the queue over
// the store; none in `cablessail run` or on Slurm): the result of the latest stored succeeded job
// of the running job's project with this spec hash and the running engine version, or nullopt.
class StoredResults {
 public:
  virtual ~StoredResults() = default;
  virtual std::optional<json> Find(const std::string& spec_hash) const = 0;
};

// What a running job may ask of its runner. `progress` returns false when the job must stop
// (cancelled, timed out or the server is shutting down); kinds then throw engine::Cancelled.
// `mission_memo`: shared mission_check curves (owned by the service or the in-process sweep
// runner, like threads), so points that differ only in margin or requirement set do not redo them.
struct RunContext {
  engine::ProgressCallback progress = [](double) { return true; };
  engine::mission::MissionMemo* mission_memo = nullptr;
  // Where a job that runs other kinds' specs (design_search) looks for their stored results.
  const StoredResults* stored_results = nullptr;
  // What the job is doing now and its kind's live numbers (e.g. nn_fk: epoch and loss), shown
  // as the job's `phase` and `live` while it runs. Cheap: the runner keeps the latest only.
  std::function<void(const std::string& phase, const json& live)> report = [](const std::string&,
                                                                              const json&) {};
};

// Thrown by a kind for a failure that is the job's, not the server's (e.g. did_not_converge).
struct JobFailure {
  std::string reason;  // invalid_spec | error | timeout | worker_lost | did_not_converge
  std::string detail;
};

// The outcome of a run: either the result document or a problem with a reason.
struct RunOutcome {
  std::optional<json> result;
  Problem error;
  bool cancelled = false;  // stopped by the progress callback
};

std::string EngineVersion();

class JobKind {
 public:
  // Loads schemas/<name>.spec.json and <name>.result.json from the embedded copies.
  JobKind(std::string name, std::string summary, double default_timeout_s);
  // With explicit schemas (kinds defined outside schemas/, e.g. in tests).
  JobKind(std::string name, std::string summary, double default_timeout_s, json spec_schema,
          json result_schema);
  virtual ~JobKind() = default;

  const std::string& name() const { return name_; }
  const std::string& summary() const { return summary_; }
  double default_timeout_s() const { return default_timeout_s_; }
  const SchemaValidator& spec_schema() const { return *spec_schema_; }
  const SchemaValidator& result_schema() const { return *result_schema_; }

  // Schema check, defaults filled, then the kind's own rules and normalisation. Errors carry
  // paths relative to the spec ("/x/3"). Returns the normalised spec, or nullopt with errors.
  std::optional<json> Normalize(const json& spec, engine::FieldErrors& errors) const;

  // Runs a normalised spec: never throws. The result gets engine_version, spec_hash and
  // wall_time_s added to what DoRun returns (which must include a one-line "summary").
  RunOutcome Run(const json& normalized_spec, const RunContext& context) const;

 protected:
  // Kind rules beyond the schema; `spec` already has defaults. May rewrite spec (expand presets).
  virtual void DoNormalize(json& spec, engine::FieldErrors& errors) const = 0;
  virtual json DoRun(const json& spec, const RunContext& context) const = 0;

 private:
  std::string name_, summary_;
  double default_timeout_s_;
  std::unique_ptr<SchemaValidator> spec_schema_, result_schema_;
};

class KindRegistry {
 public:
  void Add(std::unique_ptr<JobKind> kind);
  const JobKind* Find(const std::string& name) const;
  std::vector<const JobKind*> All() const;

 private:
  std::map<std::string, std::unique_ptr<JobKind>> kinds_;
};

// All built-in kinds, registered once (jobs/kinds/all_kinds.cpp).
const KindRegistry& BuiltinKinds();

// Schema documents compiled into the binary from schemas/ ("poly_fit.spec.json" → text).
const std::map<std::string, std::string>& EmbeddedSchemas();
json LoadSchema(const std::string& file_name);

}  // namespace cablessail::jobs
