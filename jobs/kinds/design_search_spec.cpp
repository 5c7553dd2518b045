// design_search: the spec -> DesignProblem, with every rule the schema cannot say (names, bounds,
// distributions, which kind fields a variable may set and which results a constraint may read).
#include <algorithm>
#include <cmath>
#include <set>

#include "jobs/core/canonical.hpp"
#include "jobs/kinds/design_search.hpp"

namespace cablessail::jobs::design {
namespace {

using engine::FieldErrors;
using engine::search::Distribution;
namespace search = engine::search;

std::string At(const std::string& base, size_t i) { return base + "/" + std::to_string(i); }

// The schema node a pointer names (through $ref, properties, items, oneOf/anyOf/allOf).
const json* NodeAt(const json& root, const json& node, const std::vector<std::string>& tokens,
                   size_t at, int depth) {
  const json* n = &node;
  for (int d = 0; d < 32 && n->is_object() && n->contains("$ref"); ++d) {
    const std::string ref = (*n)["$ref"];
    if (ref.rfind("#", 0) != 0) return nullptr;
    try {
      n = &root.at(json::json_pointer(ref.substr(1)));
    } catch (const json::exception&) {
      return nullptr;
    }
  }
  if (at == tokens.size() || depth > 64) return at == tokens.size() ? n : nullptr;
  if (!n->is_object()) return nullptr;
  for (const char* combo : {"oneOf", "anyOf", "allOf"}) {
    if (!n->contains(combo)) continue;
    for (const auto& branch : (*n)[combo]) {
      if (const json* found = NodeAt(root, branch, tokens, at, depth + 1)) return found;
    }
  }
  const std::string& t = tokens[at];
  if (n->contains("properties") && (*n)["properties"].contains(t))
    return NodeAt(root, (*n)["properties"][t], tokens, at + 1, depth + 1);
  const bool index = !t.empty() && t.size() < 7 && t.find_first_not_of("0123456789") == t.npos;
  if (index && n->contains("items") && (*n)["items"].is_object())
    return NodeAt(root, (*n)["items"], tokens, at + 1, depth + 1);
  if (n->contains("additionalProperties") && (*n)["additionalProperties"].is_object())
    return NodeAt(root, (*n)["additionalProperties"], tokens, at + 1, depth + 1);
  return nullptr;
}

std::optional<std::vector<std::string>> Tokens(const std::string& pointer) {
  if (pointer.empty() || pointer[0] != '/') return std::nullopt;
  try {
    json::json_pointer p(pointer);
    std::vector<std::string> tokens;
    while (!p.empty()) {
      tokens.insert(tokens.begin(), p.back());
      p.pop_back();
    }
    return tokens;
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

bool HasType(const json& node, const char* type) {
  if (!node.contains("type")) return false;
  const json& t = node["type"];
  if (t.is_string()) return t == type;
  for (const auto& e : t) {
    if (e == type) return true;
  }
  return false;
}

// "" when `pointer` names a field of `schema` (numeric if asked), else why not. `integer_only`
// (if given) says whether the field takes integers only.
std::string CheckPointer(const json& schema, const std::string& pointer, bool numeric,
                         const std::string& what, bool* integer_only = nullptr) {
  const auto tokens = Tokens(pointer);
  if (!tokens || tokens->empty()) return "must be a JSON pointer (RFC 6901) starting with /";
  const json* node = NodeAt(schema, schema, *tokens, 0, 0);
  if (node == nullptr) return "is not a field of " + what;
  if (numeric && !HasType(*node, "number") && !HasType(*node, "integer"))
    return "is not a numeric field of " + what;
  if (integer_only != nullptr)
    *integer_only = HasType(*node, "integer") && !HasType(*node, "number");
  return "";
}

void ParseEvaluations(json& spec, DesignProblem& p, FieldErrors& errors, bool normalize) {
  std::set<std::string> names;
  for (size_t i = 0; i < spec["evaluate"].size(); ++i) {
    json& e = spec["evaluate"][i];
    EvaluationDef d;
    d.name = e["name"];
    if (!names.insert(d.name).second)
      errors.push_back({At("/evaluate", i) + "/name", "is used twice"});
    const std::string kind = e["kind"];
    d.kind = kind == "design_search" ? nullptr : BuiltinKinds().Find(kind);
    if (d.kind == nullptr) {
      errors.push_back({At("/evaluate", i) + "/kind",
                        kind == "design_search" ? "a design search cannot evaluate design searches"
                                                : "unknown kind '" + kind + "'"});
    } else if (normalize) {
      FieldErrors base_errors;
      auto n = d.kind->Normalize(e["base"], base_errors);
      engine::AppendErrors(errors, At("/evaluate", i) + "/base", base_errors);
      // A normalised base stands for the numbers it was expanded into; kept only when the kind's
      // normalisation gives it back unchanged (so patching it means what patching the raw did).
      FieldErrors again;
      if (n && d.kind->Normalize(*n, again) == n) e["base"] = *n;
    }
    d.base = e["base"];
    p.evaluations.push_back(std::move(d));
  }
}

int EvaluationIndex(const DesignProblem& p, const std::string& name) {
  for (size_t i = 0; i < p.evaluations.size(); ++i) {
    if (p.evaluations[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string EvaluationNames(const DesignProblem& p) {
  std::string s;
  for (const auto& e : p.evaluations) s += (s.empty() ? "" : ", ") + e.name;
  return s;
}

std::optional<Distribution> ParseDistribution(const json& j, const std::string& at,
                                              FieldErrors& errors) {
  const std::string type = j["distribution"];
  Distribution d;
  d.kind = type == "lognormal"          ? Distribution::Kind::kLognormal
           : type == "uniform"          ? Distribution::Kind::kUniform
           : type == "truncated_normal" ? Distribution::Kind::kTruncatedNormal
                                        : Distribution::Kind::kNormal;
  const size_t before = errors.size();
  const bool moments = type != "uniform", bounds = type == "uniform" || type == "truncated_normal";
  for (const char* key : {"mean", "sd"}) {
    if (moments && !j.contains(key)) errors.push_back({at + "/" + key, "is required for " + type});
  }
  for (const char* key : {"min", "max"}) {
    if (bounds && !j.contains(key)) errors.push_back({at + "/" + key, "is required for " + type});
  }
  if (errors.size() != before) return std::nullopt;
  if (moments) {
    d.mean = j["mean"];
    d.sd = j["sd"];
    if (d.sd <= 0) errors.push_back({at + "/sd", "must be > 0"});
    if (type == "lognormal" && d.mean <= 0)
      errors.push_back({at + "/mean", "must be > 0 for lognormal"});
  }
  if (bounds) {
    d.min = j["min"];
    d.max = j["max"];
    if (d.min >= d.max) errors.push_back({at + "/max", "must be > min"});
  }
  return errors.size() == before ? std::optional<Distribution>(d) : std::nullopt;
}

void ParseVariable(const json& j, size_t i, DesignProblem& p, bool reliability,
                   FieldErrors& errors) {
  const std::string at = At("/variables", i);
  VariableDef d;
  d.v.name = j["name"];
  d.v.integer = j["integer"];
  d.paths.assign(p.evaluations.size(), "");
  if (j.contains("path") == j.contains("paths")) {
    errors.push_back(
        {at + "/path", "give either path (every evaluation) or paths {evaluation: pointer}"});
  } else if (j.contains("path")) {
    d.paths.assign(p.evaluations.size(), j["path"].get<std::string>());
  } else {
    d.per_evaluation = true;
    for (auto it = j["paths"].begin(); it != j["paths"].end(); ++it) {
      const int e = EvaluationIndex(p, it.key());
      if (e < 0)
        errors.push_back({at + "/paths/" + it.key(),
                          "unknown evaluation: must be one of " + EvaluationNames(p)});
      else
        d.paths[e] = it.value();
    }
  }
  if (reliability) {
    if (!j.contains("distribution")) {
      errors.push_back({at + "/distribution", "is required for goal reliability"});
    } else if (auto dist = ParseDistribution(j, at, errors)) {
      d.v.distribution = dist;
    }
  } else {
    if (j.contains("distribution"))
      errors.push_back({at + "/distribution", "is for goal reliability (give min and max)"});
    for (const char* key : {"min", "max"}) {
      if (!j.contains(key)) errors.push_back({at + "/" + key, "is required"});
    }
    if (j.contains("min") && j.contains("max")) {
      d.v.min = j["min"];
      d.v.max = j["max"];
      if (d.v.min >= d.v.max) errors.push_back({at + "/max", "must be > min"});
      if (j.contains("start")) {
        d.v.start = j["start"].get<double>();
        if (*d.v.start < d.v.min || *d.v.start > d.v.max)
          errors.push_back({at + "/start", "must lie within [min, max]"});
      }
    }
  }
  p.variables.push_back(std::move(d));
}

int VariableIndex(const DesignProblem& p, const std::string& name) {
  for (size_t i = 0; i < p.variables.size(); ++i) {
    if (p.variables[i].v.name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string VariableNames(const DesignProblem& p) {
  std::string s;
  for (const auto& v : p.variables) s += (s.empty() ? "" : ", ") + v.v.name;
  return s;
}

std::string Number(double v) { return CanonicalJson(json(v)); }

void ParseConstraint(const json& j, size_t i, DesignProblem& p, FieldErrors& errors) {
  const std::string at = At("/constraints", i);
  std::vector<int> of;
  if (j.contains("of")) {
    const int e = EvaluationIndex(p, j["of"]);
    if (e < 0) {
      errors.push_back({at + "/of", "unknown evaluation '" + j["of"].get<std::string>() +
                                        "': must be one of " + EvaluationNames(p)});
      return;
    }
    of.push_back(e);
  } else {
    for (size_t e = 0; e < p.evaluations.size(); ++e) of.push_back(static_cast<int>(e));
  }
  const std::string result = j["result"];
  const bool equals = j.contains("equals"), min = j.contains("min"), max = j.contains("max");
  if (!equals && !min && !max) errors.push_back({at, "needs equals, min or max"});
  if (equals && (min || max))
    errors.push_back({at + "/equals", "cannot be combined with min or max"});
  if (min && max && j["min"].get<double>() >= j["max"].get<double>())
    errors.push_back({at + "/max", "must be > min"});
  for (int e : of) {
    const auto& def = p.evaluations[e];
    if (def.kind == nullptr) continue;
    const std::string why = CheckPointer(def.kind->result_schema().schema(), result, min || max,
                                         def.kind->name() + " results");
    if (!why.empty()) {
      errors.push_back({at + "/result", why});
      return;
    }
    const std::string prefix = def.name + result;
    if (equals)
      p.checks.push_back(
          {prefix + " = " + j["equals"].dump(), e, result, Check::Op::kEquals, j["equals"], 0});
    if (min)
      p.checks.push_back(
          {prefix + " >= " + Number(j["min"]), e, result, Check::Op::kMin, nullptr, j["min"]});
    if (max)
      p.checks.push_back(
          {prefix + " <= " + Number(j["max"]), e, result, Check::Op::kMax, nullptr, j["max"]});
  }
}

void ParseGoal(const json& g, DesignProblem& p, FieldErrors& errors) {
  if (g.size() != 1) {
    errors.push_back(
        {"/goal", "must have exactly one of minimize, maximize, boundary, reliability"});
    return;
  }
  const std::string key = g.begin().key();
  const json& v = g.begin().value();
  const std::string at = "/goal/" + key;
  p.goal.kind = key == "maximize"      ? Goal::Kind::kMaximize
                : key == "boundary"    ? Goal::Kind::kBoundary
                : key == "reliability" ? Goal::Kind::kReliability
                                       : Goal::Kind::kMinimize;
  if (key == "reliability") return;
  if (v.is_string()) {
    p.goal.variable = VariableIndex(p, v);
    if (p.goal.variable < 0)
      errors.push_back({at, "unknown variable '" + v.get<std::string>() + "': must be one of " +
                                VariableNames(p)});
    return;
  }
  if (key == "boundary") {
    errors.push_back({at, "must name a variable"});
    return;
  }
  p.goal.evaluation = v.contains("of") ? EvaluationIndex(p, v["of"]) : 0;
  if (p.goal.evaluation < 0 || (!v.contains("of") && p.evaluations.size() > 1)) {
    errors.push_back({at + "/of", "must name one of the evaluations: " + EvaluationNames(p)});
    return;
  }
  p.goal.result = v["result"];
  const auto* kind = p.evaluations[p.goal.evaluation].kind;
  if (kind == nullptr) return;
  const std::string why =
      CheckPointer(kind->result_schema().schema(), p.goal.result, true, kind->name() + " results");
  if (!why.empty()) errors.push_back({at + "/result", why});
}

// Each variable path is a numeric field of its kind's spec, and that kind's normalisation of the
// base with the variables at their start keeps the value (a path it overwrites would do nothing).
void CheckPaths(const DesignProblem& p, FieldErrors& errors) {
  for (size_t e = 0; e < p.evaluations.size(); ++e) {
    const auto& def = p.evaluations[e];
    if (def.kind == nullptr) continue;
    json spec = def.base;
    bool patched = true;
    for (size_t i = 0; i < p.variables.size(); ++i) {
      const auto& var = p.variables[i];
      if (var.paths[e].empty()) continue;
      const std::string at =
          At("/variables", i) + (var.per_evaluation ? "/paths/" + def.name : "/path");
      bool integer_only = false;
      const std::string why = CheckPointer(def.kind->spec_schema().schema(), var.paths[e], true,
                                           def.kind->name() + " specs", &integer_only);
      if (!why.empty() || (integer_only && !var.v.integer)) {
        errors.push_back({at, why.empty() ? "is an integer field of " + def.kind->name() +
                                                " specs: set integer: true"
                                          : why});
        patched = false;
        continue;
      }
      const auto& v = var.v;
      const double x =
          v.distribution ? v.distribution->mean : v.start.value_or((v.min + v.max) / 2);
      try {
        spec[json::json_pointer(var.paths[e])] = VariableValue(v, x);
      } catch (const json::exception&) {
        errors.push_back({at, "cannot be set in the base of " + def.name});
        patched = false;
      }
    }
    if (!patched) continue;
    FieldErrors inner;
    const auto n = def.kind->Normalize(spec, inner);
    if (!n) {
      for (const auto& err : inner)
        errors.push_back({At("/evaluate", e) + "/base",
                          "with the variables at their start: " + err.path + " " + err.message});
      continue;
    }
    for (size_t i = 0; i < p.variables.size(); ++i) {
      const std::string& path = p.variables[i].paths[e];
      if (path.empty()) continue;
      const json* kept = nullptr;
      try {
        const json::json_pointer ptr(path);
        if (n->contains(ptr)) kept = &(*n)[ptr];
      } catch (const json::exception&) {
      }
      if (kept == nullptr || !kept->is_number() ||
          CanonicalValue(*kept) != CanonicalValue(spec[json::json_pointer(path)]))
        errors.push_back(
            {At("/variables", i) + (p.variables[i].per_evaluation ? "/paths/" + def.name : "/path"),
             "is overwritten by " + def.kind->name() + "'s normalisation of " + def.name +
                 " (it would change nothing)"});
    }
  }
}

}  // namespace

json VariableValue(const search::Variable& v, double x) {
  if (v.integer) return json(static_cast<long long>(std::llround(x)));
  return json(x);
}

std::optional<DesignProblem> ParseDesignSpec(json& spec, FieldErrors& errors, bool normalize) {
  DesignProblem p;
  const size_t before = errors.size();
  ParseEvaluations(spec, p, errors, normalize);
  const bool reliability = spec["goal"].contains("reliability");
  std::set<std::string> names;
  for (size_t i = 0; i < spec["variables"].size(); ++i) {
    ParseVariable(spec["variables"][i], i, p, reliability, errors);
    if (!names.insert(p.variables.back().v.name).second)
      errors.push_back({At("/variables", i) + "/name", "is used twice"});
  }
  for (size_t i = 0; i < spec["constraints"].size(); ++i)
    ParseConstraint(spec["constraints"][i], i, p, errors);
  ParseGoal(spec["goal"], p, errors);
  p.tolerance = spec["tolerance"];
  p.max_evaluations = spec["max_evaluations"];
  p.threads = spec["threads"];
  // (max_evaluations x evaluations is bounded by --max-search-evaluations: jobs/core/work_budget)
  if (reliability) {
    const bool numeric = std::any_of(p.checks.begin(), p.checks.end(),
                                     [](const Check& c) { return c.op != Check::Op::kEquals; });
    if (!numeric)
      errors.push_back(
          {"/constraints",
           "FORM needs at least one constraint with min or max (a continuous limit state)"});
  }
  if (normalize && errors.size() == before) CheckPaths(p, errors);
  if (errors.size() != before) return std::nullopt;
  return p;
}

}  // namespace cablessail::jobs::design
