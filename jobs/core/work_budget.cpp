#include "jobs/core/work_budget.hpp"

#include <algorithm>
#include <optional>
#include <sstream>

namespace cablessail::jobs {
namespace {

// The limits. Sized from bench/ on the 2-core development machine: each allows well over a
// hundred times a kind's default spec, and keeps the result under --max-result-bytes' default.
constexpr double kMaxSweepSolves = 200'000;        // ~40 s of prb solves; ~40 MB of rows
constexpr double kMaxTrainingProducts = 4e12;      // epochs × samples × parameters, ~25 min
constexpr double kMaxSailEvaluations = 5'000'000;  // strips × torque-curve points
constexpr double kMaxFkSolves = 250'000;           // fit nodes × node sets + validation draws

// One bounded product of a spec: where it is reported, what it is, its value and its limit.
struct Measure {
  std::string path, what;
  double value = 0, limit = 1;
};

std::size_t Count(const json& spec, const char* key, std::size_t fallback) {
  return spec.contains(key) && spec[key].is_array() ? spec[key].size() : fallback;
}

double Number(const json& spec, const char* key, double fallback) {
  return spec.contains(key) && spec[key].is_number() ? spec[key].get<double>() : fallback;
}

long NetworkParameters(int layers, int nodes) {  // 4 inputs, 7 outputs, as nn_fk builds it
  const long h = nodes;
  return 4 * h + h + (layers - 1) * (h * h + h) + h * 7 + 7;
}

std::optional<Measure> MeasureOf(const std::string& kind, const json& spec,
                                 const WorkLimits& limits) {
  if (kind == "tension_sweep") {
    const double points = spec.contains("tension_n") ? Number(spec["tension_n"], "points", 1) : 1;
    const double solves =
        points * static_cast<double>(Count(spec, "models", 1)) *
        static_cast<double>(std::max<std::size_t>(1, Count(spec, "cable_radii_m", 1)));
    return Measure{"/tension_n/points", "points × models × cable radii", solves, kMaxSweepSolves};
  }
  if (kind == "nn_fk") {
    const double products =
        Number(spec, "epochs", 0) * Number(spec, "samples", 0) *
        static_cast<double>(NetworkParameters(static_cast<int>(Number(spec, "layers", 1)),
                                              static_cast<int>(Number(spec, "nodes", 1))));
    return Measure{"/epochs", "epochs × samples × network parameters", products,
                   kMaxTrainingProducts};
  }
  if (kind == "mission_check") {
    const double evaluations = Number(spec, "elements", 0) * Number(spec, "curve_points", 0);
    return Measure{"/elements", "elements × curve_points", evaluations, kMaxSailEvaluations};
  }
  if (kind == "fk_poly") {
    const double points = spec.contains("tension_n") ? Number(spec["tension_n"], "points", 0) : 0;
    const double solves = points * static_cast<double>(Count(spec, "nodes", 1)) +
                          2 * Number(spec, "validation_points", 0);
    return Measure{"/tension_n/points", "points × node sets + 2 × validation_points", solves,
                   kMaxFkSolves};
  }
  if (kind == "design_search") {
    // Each evaluation may be run once per design point: the search's kind runs.
    const double runs =
        Number(spec, "max_evaluations", 0) * static_cast<double>(Count(spec, "evaluate", 1));
    return Measure{"/max_evaluations",
                   "max_evaluations × " + std::to_string(Count(spec, "evaluate", 1)) +
                       " evaluations = " + std::to_string(static_cast<long long>(runs)) + " runs",
                   runs, static_cast<double>(limits.max_search_evaluations)};
  }
  return std::nullopt;
}

}  // namespace

engine::FieldErrors CheckWorkBudget(const std::string& kind, const json& spec,
                                    const WorkLimits& limits) {
  engine::FieldErrors errors;
  const auto m = MeasureOf(kind, spec, limits);
  if (!m || m->value <= m->limit) return errors;
  std::ostringstream message;
  message << m->what;
  if (kind == "design_search") {
    message << "; must be <= " << m->limit << " (--max-search-evaluations)";
  } else {
    message << " is " << m->value << "; must be <= " << m->limit
            << " per job (split it into smaller jobs)";
  }
  errors.push_back({m->path, message.str()});
  return errors;
}

double JobWork(const std::string& kind, const json& spec) {
  const auto m = MeasureOf(kind, spec, WorkLimits{});
  return m ? m->value / m->limit : 0.0;
}

}  // namespace cablessail::jobs
