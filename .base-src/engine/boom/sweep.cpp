#include "engine/boom/sweep.hpp"

#include <algorithm>
#include <sstream>

#include "engine/common/status.hpp"

namespace cablessail::engine::boom {

const StaticsResult& WarmStartedStatics::Solve(const StaticsLoad& load) {
  ++solves_;
  const int out = have_warm_ ? 1 - warm_ : warm_;
  slot_[out] = SolveStatics(boom_, load, model_, options_, last_converged());
  if (slot_[out].verdict.converged) {
    warm_ = out;
    have_warm_ = true;
  }
  return slot_[out];
}

void SweepTension(const BoomSpec& boom, StaticsLoad load, std::size_t tendon,
                  const std::vector<double>& tensions, StaticsModel model,
                  const StaticsOptions& options,
                  const std::function<bool(std::size_t, const StaticsResult&)>& on_point) {
  WarmStartedStatics solver(boom, model, options);
  for (std::size_t i = 0; i < tensions.size(); ++i) {
    load.tendons.at(tendon).tension_n = tensions[i];
    if (!on_point(i, solver.Solve(load))) return;
  }
}

TensionGridResult SweepTensionGrid(
    const TensionGridSpec& spec, const std::function<bool(const TensionGridProgress&)>& on_point) {
  TensionGridResult out;
  out.tensions_n = spec.tensions_n;
  std::sort(out.tensions_n.begin(), out.tensions_n.end());
  const auto& tensions = out.tensions_n;
  const std::vector<double> radii = spec.cable_radii_m.empty()
                                        ? std::vector<double>{spec.boom.cable_radius_m}
                                        : spec.cable_radii_m;
  TensionGridProgress progress;
  progress.total = static_cast<long>(spec.models.size() * radii.size() * tensions.size());
  out.total_points = progress.total;
  for (std::size_t m = 0; m < spec.models.size(); ++m) {
    for (double radius : radii) {
      TensionGridSweep sweep;
      sweep.model = m;
      sweep.cable_radius_m = radius;
      auto boom = spec.boom;
      boom.cable_radius_m = radius;
      StaticsLoad load;
      load.tendons.push_back(spec.tendon);
      SweepTension(boom, load, 0, tensions, spec.models[m], {},
                   [&](std::size_t i, const StaticsResult& result) {
                     TensionGridPoint p;
                     p.tension_n = tensions[i];
                     p.converged = result.verdict.converged;
                     if (p.converged) {
                       ++sweep.converged_points;
                       const auto pose = result.tip.AsPoseVector();
                       p.cable_displacement_m = result.tendon_displacement_m[0];
                       p.tip_deflection_m = result.tip_deflection_m;
                       for (int k = 0; k < 7; ++k) p.pose[k] = pose[k];
                     } else if (!sweep.first_failure) {
                       std::ostringstream msg;
                       msg << "at " << p.tension_n << " N: " << result.verdict.message;
                       sweep.first_failure = msg.str();
                     }
                     sweep.points.push_back(p);
                     ++progress.done;
                     progress.model = m;
                     progress.cable_radius_m = radius;
                     if (on_point && !on_point(progress)) throw Cancelled{};
                     return true;
                   });
      out.converged_points += sweep.converged_points;
      out.sweeps.push_back(std::move(sweep));
    }
  }
  return out;
}

}  // namespace cablessail::engine::boom
