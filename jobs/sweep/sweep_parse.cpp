// A sweep request parsed and validated (axes, ranges, mode fields, collect, limits) and extended,
// each field error naming its request pointer; the points themselves come from sweep_expand.cpp.
#include <algorithm>
#include <cmath>
#include <set>

#include "jobs/core/canonical.hpp"
#include "jobs/core/request.hpp"
#include "jobs/sweep/sweep.hpp"
#include "jobs/sweep/sweep_expand.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;

std::string Index(size_t i) { return std::to_string(i); }

bool IsPositiveInt(const json& v, long long max) {
  if (!v.is_number()) return false;
  const double d = v.get<double>();
  return d == std::floor(d) && d >= 1 && d <= static_cast<double>(max);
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

// One axis object {path, values | range | distribution} at request pointer `at`.
std::optional<SweepAxis> ParseAxis(const json& j, const std::string& at, SweepMode mode,
                                   const JobKind& kind, int max_points, FieldErrors& errors) {
  if (!j.is_object()) {
    errors.push_back({at, "must be an object {path, values} or {path, range}"});
    return std::nullopt;
  }
  const size_t before = errors.size();
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() != "path" && it.key() != "values" && it.key() != "range" &&
        it.key() != "distribution") {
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
  const bool has_distribution = j.contains("distribution");
  if (static_cast<int>(has_values) + has_range + has_distribution != 1) {
    errors.push_back({at, mode == SweepMode::kSample
                              ? "needs exactly one of values, range and distribution"
                              : "needs exactly one of values and range"});
  } else if (has_distribution) {
    if (mode != SweepMode::kSample) {
      errors.push_back({at + "/distribution", "is only used in sample mode"});
    } else {
      axis.distribution = ParseDistribution(j["distribution"], at + "/distribution", errors);
      if (!axis.path.empty() && SchemaHasPath(kind.spec_schema().schema(), axis.path) &&
          !SchemaPathIsNumber(kind.spec_schema().schema(), axis.path)) {
        errors.push_back({at + "/distribution", "needs a number field; " + axis.path +
                                                    " is not a number in " + kind.name() +
                                                    " specs"});
      }
    }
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
      if (const auto sampling = kSamplingNames.Parse(s)) {
        d.sampling = *sampling;
      } else {
        errors.push_back({"/sampling", "must be one of " + kSamplingNames.Names()});
      }
    }
  } else {
    for (const char* f : {"samples", "seed", "sampling"}) {
      if (body.contains(f)) errors.push_back({std::string("/") + f, "is only used in sample mode"});
    }
  }
}

void CheckPointCount(const SweepDefinition& d, int max_points, FieldErrors& errors) {
  if (d.mode == SweepMode::kSample && d.PointsPerSample() > 1 &&
      static_cast<long long>(d.sample_batches.at(0)) * d.PointsPerSample() > max_points) {
    errors.push_back({"/samples", "a saltelli design has samples × (axes + 2) = " +
                                      std::to_string(static_cast<long long>(d.sample_batches[0]) *
                                                     d.PointsPerSample()) +
                                      " points, over this server's limit of " +
                                      std::to_string(max_points) + " (--max-sweep-points)"});
  }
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
    const auto mode = body["mode"].is_string()
                          ? kSweepModeNames.Parse(body["mode"].get<std::string>())
                          : std::nullopt;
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

// Every schema node `pointer`'s tokens reach from `node` (through oneOf/anyOf/allOf branches).
void NodesAt(const json& root, const json& node, const std::vector<std::string>& tokens, size_t at,
             int depth, std::vector<const json*>& out) {
  if (depth > 64) return;
  const json* n = ResolveRef(root, node);
  if (n == nullptr) return;
  if (at == tokens.size()) {
    out.push_back(n);
    return;
  }
  if (!n->is_object()) return;
  for (const char* combo : {"oneOf", "anyOf", "allOf"}) {
    if (n->contains(combo)) {
      for (const auto& branch : (*n)[combo]) NodesAt(root, branch, tokens, at, depth + 1, out);
    }
  }
  const std::string& t = tokens[at];
  if (n->contains("properties") && (*n)["properties"].contains(t)) {
    return NodesAt(root, (*n)["properties"][t], tokens, at + 1, depth + 1, out);
  }
  const bool numeric = !t.empty() && std::all_of(t.begin(), t.end(), ::isdigit) && t.size() < 7;
  if (numeric && n->contains("prefixItems") && std::stoul(t) < (*n)["prefixItems"].size()) {
    return NodesAt(root, (*n)["prefixItems"][std::stoul(t)], tokens, at + 1, depth + 1, out);
  }
  if (numeric && n->contains("items") && (*n)["items"].is_object()) {
    return NodesAt(root, (*n)["items"], tokens, at + 1, depth + 1, out);
  }
  if (n->contains("additionalProperties") && (*n)["additionalProperties"].is_object()) {
    return NodesAt(root, (*n)["additionalProperties"], tokens, at + 1, depth + 1, out);
  }
}

std::vector<const json*> SchemaNodesAt(const json& schema, const std::string& pointer) {
  std::vector<std::string> tokens;
  try {
    const json::json_pointer p(pointer);
    json::json_pointer walk = p;
    while (!walk.empty()) {
      tokens.insert(tokens.begin(), walk.back());
      walk.pop_back();
    }
  } catch (const json::exception&) {
    return {};
  }
  std::vector<const json*> nodes;
  if (!tokens.empty()) NodesAt(schema, schema, tokens, 0, 0, nodes);
  return nodes;
}

}  // namespace

bool SchemaHasPath(const json& schema, const std::string& pointer) {
  return !SchemaNodesAt(schema, pointer).empty();
}

bool SchemaPathIsNumber(const json& schema, const std::string& pointer) {
  for (const json* n : SchemaNodesAt(schema, pointer)) {
    if (n->is_object() && n->value("type", json()) == "number") return true;
  }
  return false;
}
}  // namespace cablessail::jobs
