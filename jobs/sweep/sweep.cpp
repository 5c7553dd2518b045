#include "jobs/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <thread>

#include "engine/fit/sampling.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/core/request.hpp"
#include "jobs/core/thread_team.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;

std::string Index(size_t i) { return std::to_string(i); }

std::optional<SweepMode> ParseMode(const std::string& s) {
  if (s == "grid") return SweepMode::kGrid;
  if (s == "zip") return SweepMode::kZip;
  if (s == "sample") return SweepMode::kSample;
  return std::nullopt;
}

bool IsPositiveInt(const json& v, long long max) {
  if (!v.is_number()) return false;
  const double d = v.get<double>();
  return d == std::floor(d) && d >= 1 && d <= static_cast<double>(max);
}

// Axis values from a grid/zip range, ascending.
std::vector<double> RangeValues(const AxisRange& r) {
  std::vector<double> v;
  if (r.spacing == "chebyshev") {
    v = engine::ChebyshevNodes(r.from, r.to, r.points);
    std::sort(v.begin(), v.end());
    if (r.from > r.to) std::reverse(v.begin(), v.end());
  } else if (r.spacing == "log") {
    for (int i = 0; i < r.points; ++i) {
      v.push_back(r.from * std::pow(r.to / r.from, static_cast<double>(i) / (r.points - 1)));
    }
    v.back() = r.to;  // exact end point, not pow's rounding of it
  } else {
    v = engine::UniformNodes(r.from, r.to, r.points);
  }
  return v;
}

// A range object at `path` (grid/zip need points >= 2; sample ignores points).
std::optional<AxisRange> ParseRange(const json& j, const std::string& path, SweepMode mode,
                                    int max_points, FieldErrors& errors) {
  if (!j.is_object()) {
    errors.push_back({path, "must be an object {from, to, points, spacing}"});
    return std::nullopt;
  }
  const size_t before = errors.size();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "from" && it.key() != "to" && it.key() != "points" && it.key() != "spacing") {
      errors.push_back({JsonPointerAppend(path, it.key()), "is not a known field"});
    }
  }
  AxisRange r;
  for (const char* end : {"from", "to"}) {
    if (!j.contains(end) || !j[end].is_number()) {
      errors.push_back({path + "/" + end, "is required and must be a finite number"});
    }
  }
  if (j.contains("spacing")) {
    r.spacing = j["spacing"].is_string() ? j["spacing"].get<std::string>() : "";
    const bool known =
        mode == SweepMode::kSample
            ? (r.spacing == "uniform" || r.spacing == "log")
            : (r.spacing == "uniform" || r.spacing == "chebyshev" || r.spacing == "log");
    if (!known) {
      errors.push_back({path + "/spacing", mode == SweepMode::kSample
                                               ? "must be uniform or log in sample mode"
                                               : "must be uniform, chebyshev or log"});
    }
  }
  if (mode != SweepMode::kSample) {
    if (!j.contains("points") || !IsPositiveInt(j["points"], max_points) ||
        j["points"].get<double>() < 2) {
      errors.push_back({path + "/points", "is required: an integer from 2 to " +
                                              std::to_string(max_points) +
                                              " (one value: use \"values\")"});
    } else {
      r.points = static_cast<int>(j["points"].get<double>());
    }
  } else if (j.contains("points")) {
    errors.push_back({path + "/points", "is not used in sample mode (set \"samples\")"});
  }
  if (errors.size() != before) return std::nullopt;
  r.from = j["from"].get<double>();
  r.to = j["to"].get<double>();
  if (r.spacing == "log" && (r.from <= 0 || r.to <= 0)) {
    errors.push_back({path, "log spacing needs from > 0 and to > 0"});
    return std::nullopt;
  }
  if (r.from == r.to) {
    errors.push_back({path + "/to", "must differ from from"});
    return std::nullopt;
  }
  return r;
}

// One axis object {path, values | range} at request pointer `at`.
std::optional<SweepAxis> ParseAxis(const json& j, const std::string& at, SweepMode mode,
                                   const JobKind& kind, int max_points, FieldErrors& errors) {
  if (!j.is_object()) {
    errors.push_back({at, "must be an object {path, values} or {path, range}"});
    return std::nullopt;
  }
  const size_t before = errors.size();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "path" && it.key() != "values" && it.key() != "range") {
      errors.push_back({JsonPointerAppend(at, it.key()), "is not a known field"});
    }
  }
  SweepAxis axis;
  if (!j.contains("path") || !j["path"].is_string()) {
    errors.push_back({at + "/path", "is required: a JSON pointer into the spec, e.g. \"/margin\""});
  } else {
    axis.path = j["path"].get<std::string>();
    bool syntax_ok = !axis.path.empty() && axis.path[0] == '/';
    if (syntax_ok) {
      try {
        (void)json::json_pointer(axis.path);
      } catch (const json::exception&) {
        syntax_ok = false;
      }
    }
    if (!syntax_ok) {
      errors.push_back({at + "/path", "must be a JSON pointer (RFC 6901) starting with /"});
    } else if (!SchemaHasPath(kind.spec_schema().schema(), axis.path)) {
      errors.push_back({at + "/path", "is not a field of " + kind.name() + " specs"});
    }
  }
  const bool has_values = j.contains("values"), has_range = j.contains("range");
  if (has_values == has_range) {
    errors.push_back({at, "needs exactly one of values and range"});
  } else if (has_values) {
    if (!j["values"].is_array() || j["values"].empty() ||
        j["values"].size() > static_cast<size_t>(max_points)) {
      errors.push_back({at + "/values", "must be a non-empty array of at most " +
                                            std::to_string(max_points) + " values"});
    } else {
      axis.values = j["values"].get<std::vector<json>>();
    }
  } else {
    axis.range = ParseRange(j["range"], at + "/range", mode, max_points, errors);
    if (axis.range && mode != SweepMode::kSample) {
      for (double v : RangeValues(*axis.range)) axis.values.emplace_back(v);
    }
  }
  if (errors.size() != before) return std::nullopt;
  return axis;
}

// Parses the collect object {column: pointer}; default {"summary": "/summary"}.
std::vector<std::pair<std::string, std::string>> ParseCollect(const json& body,
                                                              FieldErrors& errors) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!body.contains("collect")) return {{"summary", "/summary"}};
  const json& c = body["collect"];
  if (!c.is_object() || c.size() > 64) {
    errors.push_back({"/collect", "must be an object of at most 64 {column: JSON pointer}"});
    return out;
  }
  for (auto it = c.begin(); it != c.end(); ++it) {
    const std::string at = JsonPointerAppend("/collect", it.key());
    if (it.key().empty() || it.key().size() > 64) {
      errors.push_back({at, "column names must be 1 to 64 characters"});
      continue;
    }
    bool ok = it.value().is_string();
    if (ok) {
      const std::string p = it.value().get<std::string>();
      try {
        ok = !p.empty() && p[0] == '/' && (json::json_pointer(p), true);
      } catch (const json::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      errors.push_back({at, "must be a JSON pointer (RFC 6901) into the result, e.g. \"/pass\""});
    } else {
      out.emplace_back(it.key(), it.value().get<std::string>());
    }
  }
  return out;
}

// Platform-independent uniform [0, 1) from a 64-bit Mersenne Twister (std::mt19937_64 is fully
// specified by the standard; its distributions are not).
double Unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

json SampleValue(const SweepAxis& axis, double u) {
  if (!axis.range) {
    const size_t k = std::min(axis.values.size() - 1, static_cast<size_t>(u * axis.values.size()));
    return axis.values[k];
  }
  const AxisRange& r = *axis.range;
  if (r.spacing == "log") {
    return std::exp(std::log(r.from) + u * (std::log(r.to) - std::log(r.from)));
  }
  return r.from + u * (r.to - r.from);
}

// Sample batch `batch` (0 = the first submit) of `count` points.
void AppendSampleBatch(const SweepDefinition& d, size_t batch, int count, std::vector<json>& out) {
  std::mt19937_64 rng(d.seed ^ (0x9e3779b97f4a7c15ULL * (batch + 1)));
  const size_t n_axes = d.axes.size();
  std::vector<std::vector<double>> u(n_axes, std::vector<double>(count));
  for (size_t a = 0; a < n_axes; ++a) {
    if (d.sampling == Sampling::kLatinHypercube) {
      // One point per stratum [k/n, (k+1)/n) of every axis, strata shuffled per axis.
      std::vector<int> perm(count);
      std::iota(perm.begin(), perm.end(), 0);
      for (int i = count - 1; i > 0; --i) {
        const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
        std::swap(perm[i], perm[j]);
      }
      for (int i = 0; i < count; ++i) u[a][i] = (perm[i] + Unit(rng)) / count;
    } else {
      for (int i = 0; i < count; ++i) u[a][i] = Unit(rng);
    }
  }
  for (int i = 0; i < count; ++i) {
    json point = json::array();
    for (size_t a = 0; a < n_axes; ++a) point.push_back(SampleValue(d.axes[a], u[a][i]));
    out.push_back(std::move(point));
  }
}

void AppendGridBlock(const SweepDefinition& d, const std::vector<std::pair<int, int>>& block,
                     std::vector<json>& out) {
  const size_t n_axes = d.axes.size();
  std::vector<int> at(n_axes);
  for (size_t a = 0; a < n_axes; ++a) {
    if (block[a].first >= block[a].second) return;  // an empty slice: no combinations
    at[a] = block[a].first;
  }
  for (;;) {
    json point = json::array();
    for (size_t a = 0; a < n_axes; ++a) point.push_back(d.axes[a].values[at[a]]);
    out.push_back(std::move(point));
    // Odometer, last axis fastest.
    size_t a = n_axes;
    while (a > 0) {
      --a;
      if (++at[a] < block[a].second) break;
      at[a] = block[a].first;
      if (a == 0) return;
    }
  }
}

long long GridBlockSize(const std::vector<std::pair<int, int>>& block) {
  long long n = 1;
  for (const auto& [b, e] : block) n *= std::max(0, e - b);
  return n;
}

// Maps a child-spec error path to the request field that caused it: the axis value when the
// path lies under an axis path, otherwise the base.
std::string RequestPathFor(const SweepDefinition& d, const std::string& spec_path,
                           const std::vector<int>& value_index) {
  for (size_t a = 0; a < d.axes.size(); ++a) {
    const std::string& p = d.axes[a].path;
    if (spec_path == p || spec_path.rfind(p + "/", 0) == 0) {
      if (d.axes[a].range) return "/axes/" + Index(a) + "/range";
      return "/axes/" + Index(a) + "/values/" + std::to_string(value_index[a]);
    }
  }
  return "/base" + spec_path;
}

// The index of each point's value within its axis (for error paths); -1 for sampled ranges.
std::vector<int> ValueIndices(const SweepDefinition& d, const json& point) {
  std::vector<int> idx(d.axes.size(), -1);
  for (size_t a = 0; a < d.axes.size(); ++a) {
    const auto& v = d.axes[a].values;
    const auto it = std::find(v.begin(), v.end(), point[a]);
    if (it != v.end()) idx[a] = static_cast<int>(it - v.begin());
  }
  return idx;
}

struct PointErrors {
  struct Entry {
    std::string path, message;
    int first_point = 0, count = 0;
  };
  std::vector<Entry> entries;
  std::map<std::pair<std::string, std::string>, size_t> by_key;
  int failed_points = 0;

  void Add(const std::string& path, const std::string& message, int point) {
    const auto key = std::make_pair(path, message);
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      by_key[key] = entries.size();
      entries.push_back({path, message, point, 1});
    } else {
      ++entries[it->second].count;
    }
  }
};

// Builds and normalises the children of `points` (indices from `first_index`); errors name the
// point and the request field.
std::variant<std::vector<SweepChild>, Problem> MakeChildren(const SweepDefinition& d,
                                                            const JobKind& kind,
                                                            const std::vector<json>& points,
                                                            int first_index) {
  // Each point is validated on its own (in parallel; every slot is written by one thread, so the
  // outcome does not depend on the threads), then the errors are gathered in point order.
  const int n = static_cast<int>(points.size());
  std::vector<std::optional<SweepChild>> made(n);
  std::vector<FieldErrors> point_errors(n);
  const int threads =
      n < 256 ? 1 : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  ThreadTeam team(threads);
  team.For(n, [&](int i) {
    json spec = d.base;
    FieldErrors& errors = point_errors[i];
    for (size_t a = 0; a < d.axes.size(); ++a) {
      try {
        spec[json::json_pointer(d.axes[a].path)] = points[i][a];
      } catch (const json::exception&) {
        errors.push_back({d.axes[a].path, "cannot be set in this base spec"});
      }
    }
    std::optional<json> normalized;
    if (errors.empty()) normalized = kind.Normalize(CanonicalValue(spec), errors);
    if (!errors.empty() || !normalized) return;
    SweepChild child;
    child.index = first_index + i;
    child.values = CanonicalValue(points[i]);
    child.spec = CanonicalJson(*normalized);
    child.spec_hash = SpecHashOfCanonical(kind.name(), child.spec);
    made[i] = std::move(child);
  });
  std::vector<SweepChild> children;
  children.reserve(points.size());
  PointErrors bad;
  for (int i = 0; i < n; ++i) {
    if (made[i]) {
      children.push_back(std::move(*made[i]));
      continue;
    }
    ++bad.failed_points;
    const auto value_index = ValueIndices(d, points[i]);
    for (const auto& e : point_errors[i]) {
      bad.Add(RequestPathFor(d, e.path, value_index), "spec field " + e.path + " " + e.message,
              first_index + i);
    }
  }
  if (bad.failed_points == 0) return children;
  FieldErrors errors;
  for (const auto& e : bad.entries) {
    if (static_cast<int>(errors.size()) >= kMaxReportedPointErrors) break;
    std::string where = "point " + std::to_string(e.first_point);
    if (e.count > 1) where += " and " + std::to_string(e.count - 1) + " more";
    errors.push_back({e.path, where + ": " + e.message});
  }
  Problem p =
      MakeProblem(Code::kUnprocessable,
                  std::to_string(bad.failed_points) + " of " + std::to_string(points.size()) +
                      " sweep point(s) failed validation; nothing was queued",
                  std::move(errors));
  p.reason = "invalid_spec";
  return p;
}

Problem Invalid(FieldErrors errors) {
  const std::string detail =
      std::to_string(errors.size()) + " field(s) failed validation; see errors";
  Problem p = MakeProblem(Code::kUnprocessable, detail, std::move(errors));
  p.reason = "invalid_spec";
  return p;
}

void CheckAxisPaths(const std::vector<SweepAxis>& axes, FieldErrors& errors) {
  for (size_t a = 0; a < axes.size(); ++a) {
    for (size_t b = 0; b < a; ++b) {
      const std::string &pa = axes[a].path, &pb = axes[b].path;
      if (pa == pb || pa.rfind(pb + "/", 0) == 0 || pb.rfind(pa + "/", 0) == 0) {
        errors.push_back(
            {"/axes/" + Index(a) + "/path", "overlaps axis " + Index(b) + " (" + pb + ")"});
      }
    }
  }
}

// The mode-specific fields (samples, seed, sampling) and the point count check.
void ParseModeFields(const json& body, SweepDefinition& d, int max_points, FieldErrors& errors) {
  if (d.mode == SweepMode::kSample) {
    if (!body.contains("samples") || !IsPositiveInt(body["samples"], max_points)) {
      errors.push_back({"/samples", "is required in sample mode: an integer from 1 to " +
                                        std::to_string(max_points)});
    } else {
      d.sample_batches = {static_cast<int>(body["samples"].get<double>())};
    }
    if (body.contains("seed")) {
      const json& s = body["seed"];
      if (!s.is_number_integer() || s.get<long long>() < 0) {
        errors.push_back({"/seed", "must be an integer >= 0"});
      } else {
        d.seed = s.get<std::uint64_t>();
      }
    }
    if (body.contains("sampling")) {
      const std::string s = body["sampling"].is_string() ? body["sampling"].get<std::string>() : "";
      if (s == "latin_hypercube") {
        d.sampling = Sampling::kLatinHypercube;
      } else if (s == "uniform_random") {
        d.sampling = Sampling::kUniformRandom;
      } else {
        errors.push_back({"/sampling", "must be latin_hypercube or uniform_random"});
      }
    }
  } else {
    for (const char* f : {"samples", "seed", "sampling"}) {
      if (body.contains(f)) errors.push_back({std::string("/") + f, "is only used in sample mode"});
    }
  }
}

void CheckPointCount(const SweepDefinition& d, int max_points, FieldErrors& errors) {
  if (d.mode == SweepMode::kZip) {
    for (size_t a = 1; a < d.axes.size(); ++a) {
      if (d.axes[a].values.size() != d.axes[0].values.size()) {
        errors.push_back({"/axes/" + Index(a), "zip needs axes of equal length (" +
                                                   Index(d.axes[a].values.size()) + " vs " +
                                                   Index(d.axes[0].values.size()) + ")"});
      }
    }
  }
  if (d.mode == SweepMode::kGrid) {
    long double n = 1;
    for (const auto& a : d.axes) n *= static_cast<long double>(a.values.size());
    if (n > max_points) {
      const std::string count = n < 1e18L ? std::to_string(static_cast<long long>(n)) : "over 1e18";
      errors.push_back({"/axes", "the grid has " + count + " points, over this server's limit of " +
                                     std::to_string(max_points) + " (--max-sweep-points)"});
    }
  }
}

}  // namespace

std::string_view SweepModeName(SweepMode mode) {
  switch (mode) {
    case SweepMode::kGrid:
      return "grid";
    case SweepMode::kZip:
      return "zip";
    case SweepMode::kSample:
      return "sample";
  }
  return "grid";
}

std::string SweepState(const SweepProgress& p, bool cancel_requested) {
  const std::int64_t live = p.queued + p.running;
  const std::int64_t done = p.succeeded + p.failed + p.cancelled;
  if (live == 0) {
    if (cancel_requested && p.cancelled > 0) return "cancelled";
    return p.failed + p.cancelled > 0 ? "failed" : "succeeded";
  }
  return p.running == 0 && done == 0 ? "queued" : "running";
}

double SweepFraction(const SweepProgress& p) {
  const double total =
      static_cast<double>(p.queued + p.running + p.succeeded + p.failed + p.cancelled);
  if (total == 0) return 1.0;
  return (static_cast<double>(p.succeeded + p.failed + p.cancelled) + p.running_progress) / total;
}

std::optional<double> SweepEtaSeconds(const SweepProgress& p, int parallel) {
  const double remaining = static_cast<double>(p.queued + p.running) - p.running_progress;
  if (remaining <= 0) return 0.0;
  if (p.mean_child_s <= 0) return std::nullopt;
  const double lanes = std::max(1.0, std::min<double>(parallel, p.queued + p.running));
  return remaining * p.mean_child_s / lanes;
}

int SweepDefinition::PointCount() const {
  long long n = 0;
  switch (mode) {
    case SweepMode::kGrid:
      for (const auto& b : grid_blocks) n += GridBlockSize(b);
      break;
    case SweepMode::kZip:
      n = axes.empty() ? 0 : static_cast<long long>(axes[0].values.size());
      break;
    case SweepMode::kSample:
      for (int b : sample_batches) n += b;
      break;
  }
  return static_cast<int>(n);
}

std::vector<json> ExpandPoints(const SweepDefinition& d) {
  std::vector<json> out;
  switch (d.mode) {
    case SweepMode::kGrid:
      for (const auto& block : d.grid_blocks) AppendGridBlock(d, block, out);
      break;
    case SweepMode::kZip:
      for (size_t i = 0; !d.axes.empty() && i < d.axes[0].values.size(); ++i) {
        json point = json::array();
        for (const auto& a : d.axes) point.push_back(a.values[i]);
        out.push_back(std::move(point));
      }
      break;
    case SweepMode::kSample:
      for (size_t b = 0; b < d.sample_batches.size(); ++b) {
        AppendSampleBatch(d, b, d.sample_batches[b], out);
      }
      break;
  }
  return out;
}

json SweepDefinition::ToJson() const {
  json axes_json = json::array();
  for (const auto& a : axes) {
    json aj = {{"path", a.path}};
    if (a.range) {
      aj["range"] = {{"from", a.range->from}, {"to", a.range->to}, {"spacing", a.range->spacing}};
      if (a.range->points > 0) aj["range"]["points"] = a.range->points;
    }
    if (mode != SweepMode::kSample || !a.range) aj["values"] = a.values;
    axes_json.push_back(std::move(aj));
  }
  json collect_json = json::object();
  for (const auto& [name, pointer] : collect) collect_json[name] = pointer;
  json j = {{"kind", kind},
            {"base", base},
            {"axes", axes_json},
            {"mode", SweepModeName(mode)},
            {"collect", collect_json},
            {"reuse", reuse ? "if_succeeded" : "never"},
            {"max_parallel", max_parallel ? json(*max_parallel) : json(nullptr)},
            {"name", name ? json(*name) : json(nullptr)},
            {"tags", tags}};
  if (mode == SweepMode::kSample) {
    j["samples"] = PointCount();
    j["sample_batches"] = sample_batches;
    j["seed"] = seed;
    j["sampling"] = sampling == Sampling::kLatinHypercube ? "latin_hypercube" : "uniform_random";
  }
  if (mode == SweepMode::kGrid) j["grid_blocks"] = grid_blocks;
  return j;
}

SweepDefinition SweepDefinition::FromJson(const json& j) {
  SweepDefinition d;
  d.kind = j.at("kind").get<std::string>();
  d.base = j.at("base");
  d.mode = ParseMode(j.at("mode").get<std::string>()).value_or(SweepMode::kGrid);
  for (const auto& aj : j.at("axes")) {
    SweepAxis a;
    a.path = aj.at("path").get<std::string>();
    if (aj.contains("values")) a.values = aj["values"].get<std::vector<json>>();
    if (aj.contains("range")) {
      AxisRange r;
      r.from = aj["range"].at("from").get<double>();
      r.to = aj["range"].at("to").get<double>();
      r.spacing = aj["range"].value("spacing", "uniform");
      r.points = aj["range"].value("points", 0);
      a.range = r;
    }
    d.axes.push_back(std::move(a));
  }
  for (auto it = j.at("collect").begin(); it != j.at("collect").end(); ++it) {
    d.collect.emplace_back(it.key(), it.value().get<std::string>());
  }
  d.reuse = j.value("reuse", "if_succeeded") == "if_succeeded";
  if (j.contains("max_parallel") && !j["max_parallel"].is_null()) {
    d.max_parallel = j["max_parallel"].get<int>();
  }
  if (j.contains("name") && !j["name"].is_null()) d.name = j["name"].get<std::string>();
  d.tags = j.value("tags", std::vector<std::string>{});
  if (d.mode == SweepMode::kSample) {
    d.sample_batches = j.at("sample_batches").get<std::vector<int>>();
    d.seed = j.at("seed").get<std::uint64_t>();
    d.sampling = j.value("sampling", "latin_hypercube") == "uniform_random"
                     ? Sampling::kUniformRandom
                     : Sampling::kLatinHypercube;
  }
  if (d.mode == SweepMode::kGrid) {
    d.grid_blocks = j.at("grid_blocks").get<std::vector<std::vector<std::pair<int, int>>>>();
  }
  return d;
}

std::variant<PreparedSweep, Problem> ParseSweepRequest(const json& body, const KindRegistry& kinds,
                                                       const SweepLimits& limits) {
  if (!body.is_object()) return Invalid({{"", "must be an object"}});
  static const auto& kFields = *new const std::set<std::string>{
      "kind",     "base",    "axes", "mode", "samples",      "seed",
      "sampling", "collect", "name", "tags", "max_parallel", "reuse"};
  FieldErrors errors;
  for (auto it = body.begin(); it != body.end(); ++it) {
    if (!kFields.count(it.key())) {
      errors.push_back({JsonPointerAppend("", it.key()), "is not a known field"});
    }
  }
  SweepDefinition d;
  const JobKind* kind = FindKindField(body, kinds, errors);
  if (!body.contains("base") || !body["base"].is_object()) {
    errors.push_back({"/base", "is required: the spec every point starts from (an object)"});
  } else {
    d.base = body["base"];
  }
  if (body.contains("mode")) {
    const auto mode =
        body["mode"].is_string() ? ParseMode(body["mode"].get<std::string>()) : std::nullopt;
    if (!mode) {
      errors.push_back({"/mode", "must be grid, zip or sample"});
    } else {
      d.mode = *mode;
    }
  }
  ParseModeFields(body, d, limits.max_points, errors);
  if (!body.contains("axes") || !body["axes"].is_array() || body["axes"].empty() ||
      body["axes"].size() > 16) {
    errors.push_back({"/axes", "is required: an array of 1 to 16 axes"});
  } else if (kind != nullptr) {
    for (size_t a = 0; a < body["axes"].size(); ++a) {
      auto axis =
          ParseAxis(body["axes"][a], "/axes/" + Index(a), d.mode, *kind, limits.max_points, errors);
      if (axis) d.axes.push_back(std::move(*axis));
    }
    CheckAxisPaths(d.axes, errors);
  }
  d.collect = ParseCollect(body, errors);
  ParseNameAndTags(body, d.name, d.tags, errors);
  if (body.contains("max_parallel")) {
    if (!IsPositiveInt(body["max_parallel"], 100000)) {
      errors.push_back({"/max_parallel", "must be an integer from 1 to 100000"});
    } else {
      d.max_parallel = static_cast<int>(body["max_parallel"].get<double>());
    }
  }
  if (body.contains("reuse")) {
    const std::string r = body["reuse"].is_string() ? body["reuse"].get<std::string>() : "";
    if (r != "if_succeeded" && r != "never") {
      errors.push_back({"/reuse", "must be if_succeeded or never"});
    }
    d.reuse = r != "never";
  }
  if (errors.empty()) CheckPointCount(d, limits.max_points, errors);
  if (!errors.empty()) return Invalid(std::move(errors));
  d.kind = kind->name();
  if (d.mode == SweepMode::kGrid) {
    std::vector<std::pair<int, int>> block;
    for (const auto& a : d.axes) block.emplace_back(0, static_cast<int>(a.values.size()));
    d.grid_blocks = {block};
  }
  auto children = MakeChildren(d, *kind, ExpandPoints(d), 0);
  if (auto* p = std::get_if<Problem>(&children)) return *p;
  PreparedSweep out;
  out.definition = std::move(d);
  out.children = std::move(std::get<std::vector<SweepChild>>(children));
  out.request_hash = Sha256Hex(CanonicalJson(body));
  out.timeout_s = kind->default_timeout_s();
  return out;
}

std::variant<PreparedSweep, Problem> ExtendSweep(const SweepDefinition& current, const json& body,
                                                 const KindRegistry& kinds,
                                                 const SweepLimits& limits) {
  const JobKind* kind = kinds.Find(current.kind);
  if (kind == nullptr)
    return MakeProblem(Code::kConflict, "this server has no kind " + current.kind);
  FieldErrors errors;
  if (!body.is_object()) return Invalid({{"", "must be an object {axes} or {samples}"}});
  for (auto it = body.begin(); it != body.end(); ++it) {
    if (it.key() != "axes" && it.key() != "samples") {
      errors.push_back({JsonPointerAppend("", it.key()), "is not a known field"});
    }
  }
  SweepDefinition d = current;
  const int before = current.PointCount();
  if (current.mode == SweepMode::kSample) {
    if (!body.contains("samples") || !IsPositiveInt(body["samples"], limits.max_points)) {
      errors.push_back({"/samples", "is required to extend a sample sweep: an integer >= 1"});
    } else {
      d.sample_batches.push_back(static_cast<int>(body["samples"].get<double>()));
    }
    if (body.contains("axes")) errors.push_back({"/axes", "a sample sweep extends by samples"});
  } else if (!body.contains("axes") || !body["axes"].is_array() || body["axes"].empty()) {
    errors.push_back({"/axes", "is required: [{path, values | range}] with the values to add"});
  } else {
    std::set<size_t> extended;
    for (size_t i = 0; i < body["axes"].size(); ++i) {
      const std::string at = "/axes/" + Index(i);
      auto add = ParseAxis(body["axes"][i], at, current.mode, *kind, limits.max_points, errors);
      if (!add) continue;
      const auto it = std::find_if(d.axes.begin(), d.axes.end(),
                                   [&](const SweepAxis& a) { return a.path == add->path; });
      if (it == d.axes.end()) {
        errors.push_back({at + "/path", "is not an axis of this sweep"});
        continue;
      }
      const size_t a = static_cast<size_t>(it - d.axes.begin());
      extended.insert(a);
      const int old_size = static_cast<int>(it->values.size());
      it->values.insert(it->values.end(), add->values.begin(), add->values.end());
      if (current.mode == SweepMode::kGrid) {
        std::vector<std::pair<int, int>> block;
        for (const auto& ax : d.axes) block.emplace_back(0, static_cast<int>(ax.values.size()));
        block[a] = {old_size, static_cast<int>(it->values.size())};
        d.grid_blocks.push_back(block);
      }
    }
    if (current.mode == SweepMode::kZip && extended.size() != d.axes.size()) {
      errors.push_back({"/axes", "a zip sweep extends every axis by the same count"});
    }
    if (errors.empty()) CheckPointCount(d, limits.max_points, errors);
  }
  if (errors.empty() && d.PointCount() > limits.max_points) {
    errors.push_back({"", "the sweep would have " + std::to_string(d.PointCount()) +
                              " points, over this server's limit of " +
                              std::to_string(limits.max_points)});
  }
  if (!errors.empty()) return Invalid(std::move(errors));
  auto all = ExpandPoints(d);
  std::vector<json> fresh(all.begin() + before, all.end());
  auto children = MakeChildren(d, *kind, fresh, before);
  if (auto* p = std::get_if<Problem>(&children)) return *p;
  PreparedSweep out;
  out.definition = std::move(d);
  out.children = std::move(std::get<std::vector<SweepChild>>(children));
  out.timeout_s = kind->default_timeout_s();
  return out;
}

json CollectValues(const json& result,
                   const std::vector<std::pair<std::string, std::string>>& cols) {
  json out = json::array();
  for (const auto& [name, pointer] : cols) {
    const json::json_pointer p(pointer);
    out.push_back(result.contains(p) ? result.at(p) : json(nullptr));
  }
  return out;
}

namespace {

std::vector<std::string> TableColumns(const SweepDefinition& d) {
  std::vector<std::string> cols = {"index"};
  for (const auto& a : d.axes) cols.push_back(a.path);
  for (const auto& c : d.collect) cols.push_back(c.first);
  for (const char* c : {"state", "reason", "job_id"}) cols.emplace_back(c);
  return cols;
}

// "[a,b]" → "a,b" (JSON array text as stored).
std::string_view Inner(const std::string& array_text) {
  if (array_text.size() < 2) return {};
  return std::string_view(array_text).substr(1, array_text.size() - 2);
}

std::string CsvField(const json& v) {
  if (v.is_null()) return "";
  std::string text = v.is_string() ? v.get<std::string>() : v.dump();
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

}  // namespace

std::string SweepTableJson(const SweepDefinition& d, const std::vector<SweepRow>& rows) {
  std::string out = "{\"columns\":" + json(TableColumns(d)).dump() + ",\"rows\":[";
  std::string nulls;
  for (size_t i = 0; i < d.collect.size(); ++i) nulls += i ? ",null" : "null";
  for (size_t r = 0; r < rows.size(); ++r) {
    const SweepRow& row = rows[r];
    if (r > 0) out += ',';
    out += '[' + std::to_string(row.index);
    if (!d.axes.empty()) (out += ',') += Inner(row.point);
    if (!d.collect.empty()) {
      out += ',';
      if (row.collected) {
        out += Inner(*row.collected);
      } else {
        out += nulls;
      }
    }
    out += ',' + json(row.state).dump() + ',' + (row.reason ? json(*row.reason).dump() : "null") +
           ',' + json(row.job_id).dump() + ']';
  }
  return out + "]}";
}

std::string SweepTableCsv(const SweepDefinition& d, const std::vector<SweepRow>& rows) {
  std::string out;
  const auto cols = TableColumns(d);
  for (size_t i = 0; i < cols.size(); ++i) (out += i ? "," : "") += CsvField(cols[i]);
  out += "\r\n";
  for (const SweepRow& row : rows) {
    out += std::to_string(row.index);
    for (const auto& v : json::parse(row.point)) (out += ',') += CsvField(v);
    if (row.collected) {
      for (const auto& v : json::parse(*row.collected)) (out += ',') += CsvField(v);
    } else {
      out.append(d.collect.size(), ',');
    }
    out += ',' + std::string(StateName(row.state)) + ',' +
           (row.reason ? CsvField(*row.reason) : "") + ',' + row.job_id;
    out += "\r\n";
  }
  return out;
}

namespace {

const json* ResolveRef(const json& root, const json& node) {
  const json* n = &node;
  for (int depth = 0; depth < 32 && n->is_object() && n->contains("$ref"); ++depth) {
    const std::string ref = (*n)["$ref"].get<std::string>();
    if (ref.rfind("#", 0) != 0) return nullptr;
    try {
      n = &root.at(json::json_pointer(ref.substr(1)));
    } catch (const json::exception&) {
      return nullptr;
    }
  }
  return n;
}

bool HasPathFrom(const json& root, const json& node, const std::vector<std::string>& tokens,
                 size_t at, int depth) {
  if (depth > 64) return false;
  const json* n = ResolveRef(root, node);
  if (n == nullptr) return false;
  if (at == tokens.size()) return true;
  if (!n->is_object()) return false;
  for (const char* combo : {"oneOf", "anyOf", "allOf"}) {
    if (n->contains(combo)) {
      for (const auto& branch : (*n)[combo]) {
        if (HasPathFrom(root, branch, tokens, at, depth + 1)) return true;
      }
    }
  }
  const std::string& t = tokens[at];
  if (n->contains("properties") && (*n)["properties"].contains(t)) {
    return HasPathFrom(root, (*n)["properties"][t], tokens, at + 1, depth + 1);
  }
  const bool numeric = !t.empty() && std::all_of(t.begin(), t.end(), ::isdigit) && t.size() < 7;
  if (numeric && n->contains("prefixItems") && std::stoul(t) < (*n)["prefixItems"].size()) {
    return HasPathFrom(root, (*n)["prefixItems"][std::stoul(t)], tokens, at + 1, depth + 1);
  }
  if (numeric && n->contains("items") && (*n)["items"].is_object()) {
    return HasPathFrom(root, (*n)["items"], tokens, at + 1, depth + 1);
  }
  if (n->contains("additionalProperties") && (*n)["additionalProperties"].is_object()) {
    return HasPathFrom(root, (*n)["additionalProperties"], tokens, at + 1, depth + 1);
  }
  return false;
}

}  // namespace

bool SchemaHasPath(const json& schema, const std::string& pointer) {
  std::vector<std::string> tokens;
  try {
    const json::json_pointer p(pointer);
    json::json_pointer walk = p;
    while (!walk.empty()) {
      tokens.insert(tokens.begin(), walk.back());
      walk.pop_back();
    }
  } catch (const json::exception&) {
    return false;
  }
  return !tokens.empty() && HasPathFrom(schema, schema, tokens, 0, 0);
}

}  // namespace cablessail::jobs
