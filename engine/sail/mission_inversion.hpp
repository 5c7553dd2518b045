// Internal to the mission check: the first crossing of a case's curve with the required torque,
// found on the curve's local interpolant when it can say the root to a tenth of the tolerance,
// else by Brent on the model (see "Inversion" in mission.hpp).
#pragma once

#include <optional>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/mission_curve.hpp"

namespace cablessail::engine::mission::detail {

struct Inversion {
  bool reachable = false;
  double x = 0.0;  // the actuation at the root
  Sample at_x;     // the case's point there (from the model, or the interpolant)
  Verdict verdict;
  double max_torque = 0.0, x_at_max = 0.0;
  std::optional<double> largest_solvable;  // set when the statics fails below the limit
  std::vector<CurvePoint> points;          // the curve as reported
  bool interpolated = false;               // the root from the curve's interpolant, not the model
};

// The first bracket of torque(x) = target on the sampled curve `c` (columns `layout`), solved on
// the curve (auto, when accurate) or by Brent on the model `eval` to x_tol. `model_resolution`:
// the fraction of the actuation to which the model itself determines its root (the statics'
// residual tolerance when a statics solve is behind each point, 0 for a sail-only curve); the
// curve's root is accepted only when that, too, is within a tenth of x_tol.
Inversion Invert(const CurveSamples& c, CurveLayout layout, const CaseEval& eval, double target,
                 double x_tol, RootFinding method, double model_resolution);

}  // namespace cablessail::engine::mission::detail
