#include "engine/boom/sweep.hpp"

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

}  // namespace cablessail::engine::boom
