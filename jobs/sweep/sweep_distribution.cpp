// A sample axis' distribution: {"type", parameters} parsed and checked (each error naming its
// request pointer) and written back in the stored form (relative_sd resolved into sd).
#include <algorithm>
#include <cmath>

#include "jobs/core/request.hpp"
#include "jobs/sweep/sweep_expand.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
using engine::stats::Distribution;
using engine::stats::DistributionType;
using engine::stats::kDistributionNames;

// The parameters each type takes (sd may be given as relative_sd = sd / |mean|).
std::vector<std::string> Parameters(DistributionType type) {
  switch (type) {
    case DistributionType::kNormal:
    case DistributionType::kLognormal:
      return {"mean", "sd"};
    case DistributionType::kUniform:
      return {"min", "max"};
    case DistributionType::kTruncatedNormal:
      return {"mean", "sd", "min", "max"};
    case DistributionType::kTriangular:
      return {"min", "mode", "max"};
  }
  return {};
}

double* Slot(Distribution& d, const std::string& name) {
  if (name == "mean") return &d.mean;
  if (name == "sd") return &d.sd;
  if (name == "min") return &d.min;
  if (name == "max") return &d.max;
  return &d.mode;
}

}  // namespace

std::optional<Distribution> ParseDistribution(const json& j, const std::string& at,
                                              FieldErrors& errors) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) {
    errors.push_back(
        {at, "must be an object {type, ...parameters}; type one of " + kDistributionNames.Names()});
    return std::nullopt;
  }
  const auto type = kDistributionNames.Parse(j["type"].get<std::string>());
  if (!type) {
    errors.push_back(
        {at + "/type", "is not a known distribution: one of " + kDistributionNames.Names()});
    return std::nullopt;
  }
  const size_t before = errors.size();
  const auto params = Parameters(*type);
  const bool takes_sd = std::find(params.begin(), params.end(), "sd") != params.end();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const bool known = it.key() == "type" ||
                       std::find(params.begin(), params.end(), it.key()) != params.end() ||
                       (takes_sd && it.key() == "relative_sd");
    if (!known) {
      errors.push_back({JsonPointerAppend(at, it.key()),
                        "is not a parameter of " + j["type"].get<std::string>()});
    }
  }
  Distribution d;
  d.type = *type;
  for (const auto& name : params) {
    const bool relative = name == "sd" && !j.contains("sd") && j.contains("relative_sd");
    const std::string key = relative ? "relative_sd" : name;
    if (name == "sd" && j.contains("sd") && j.contains("relative_sd")) {
      errors.push_back({at + "/relative_sd", "give sd or relative_sd, not both"});
    } else if (!j.contains(key) || !j[key].is_number()) {
      errors.push_back({at + "/" + key, name == "sd" ? "is required (or relative_sd): a number > 0"
                                                     : "is required: a finite number"});
    } else {
      *Slot(d, name) = j[key].get<double>();
    }
  }
  if (errors.size() != before) return std::nullopt;
  if (j.contains("relative_sd") && !j.contains("sd")) {
    const double relative = j["relative_sd"].get<double>();
    if (!(relative > 0)) {
      errors.push_back({at + "/relative_sd", "must be > 0"});
      return std::nullopt;
    }
    d.sd = relative * std::abs(d.mean);
  }
  const auto problem = engine::stats::CheckDistribution(d);
  if (!problem.message.empty()) {
    errors.push_back({problem.field.empty() ? at : at + "/" + problem.field, problem.message});
    return std::nullopt;
  }
  return d;
}

json DistributionJson(const Distribution& d) {
  json j = {{"type", kDistributionNames.Name(d.type)}};
  Distribution copy = d;
  for (const auto& name : Parameters(d.type)) j[name] = *Slot(copy, name);
  return j;
}

}  // namespace cablessail::jobs
