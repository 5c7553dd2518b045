#include "jobs/core/work_budget.hpp"

#include <sstream>

namespace cablessail::jobs {
namespace {

// The limits. Sized from bench/ on the 2-core development machine: each allows well over a
// hundred times a kind's default spec, and keeps the result under --max-result-bytes' default.
constexpr double kMaxSweepSolves = 200'000;        // ~40 s of prb solves; ~40 MB of rows
constexpr double kMaxTrainingProducts = 4e12;      // epochs × samples × parameters, ~25 min
constexpr double kMaxSailEvaluations = 5'000'000;  // strips × torque-curve points
constexpr double kMaxFkSolves = 250'000;           // fit nodes × node sets + validation draws

std::size_t Count(const json& spec, const char* key, std::size_t fallback) {
  return spec.contains(key) && spec[key].is_array() ? spec[key].size() : fallback;
}

double Number(const json& spec, const char* key, double fallback) {
  return spec.contains(key) && spec[key].is_number() ? spec[key].get<double>() : fallback;
}

std::string Limit(const std::string& what, double value, double limit) {
  std::ostringstream m;
  m << what << " is " << value << "; must be <= " << limit
    << " per job (split it into smaller jobs)";
  return m.str();
}

long NetworkParameters(int layers, int nodes) {  // 4 inputs, 7 outputs, as nn_fk builds it
  const long h = nodes;
  return 4 * h + h + (layers - 1) * (h * h + h) + h * 7 + 7;
}

}  // namespace

engine::FieldErrors CheckWorkBudget(const std::string& kind, const json& spec) {
  engine::FieldErrors errors;
  if (kind == "tension_sweep") {
    const double points = spec.contains("tension_n") ? Number(spec["tension_n"], "points", 1) : 1;
    const double solves =
        points * static_cast<double>(Count(spec, "models", 1)) *
        static_cast<double>(std::max<std::size_t>(1, Count(spec, "cable_radii_m", 1)));
    if (solves > kMaxSweepSolves) {
      errors.push_back(
          {"/tension_n/points", Limit("points × models × cable radii", solves, kMaxSweepSolves)});
    }
  } else if (kind == "nn_fk") {
    const double products =
        Number(spec, "epochs", 0) * Number(spec, "samples", 0) *
        static_cast<double>(NetworkParameters(static_cast<int>(Number(spec, "layers", 1)),
                                              static_cast<int>(Number(spec, "nodes", 1))));
    if (products > kMaxTrainingProducts) {
      errors.push_back({"/epochs", Limit("epochs × samples × network parameters", products,
                                         kMaxTrainingProducts)});
    }
  } else if (kind == "mission_check") {
    const double evaluations = Number(spec, "elements", 0) * Number(spec, "curve_points", 0);
    if (evaluations > kMaxSailEvaluations) {
      errors.push_back(
          {"/elements", Limit("elements × curve_points", evaluations, kMaxSailEvaluations)});
    }
  } else if (kind == "fk_poly") {
    const double points = spec.contains("tension_n") ? Number(spec["tension_n"], "points", 0) : 0;
    const double solves = points * static_cast<double>(Count(spec, "nodes", 1)) +
                          2 * Number(spec, "validation_points", 0);
    if (solves > kMaxFkSolves) {
      errors.push_back({"/tension_n/points",
                        Limit("points × node sets + 2 × validation_points", solves, kMaxFkSolves)});
    }
  }
  return errors;
}

}  // namespace cablessail::jobs
