// Warm-started statics: successive solves of one boom, each seeded by the last converged result.
// This is the continuation every tension sweep uses (boom_statics' tension_sweep, the motor_run
// boom load, fk_poly, prototype_compare, the nn_fk data set chains and the mission check): solving
// tensions in ascending order from the previous shape converges in a few Newton iterations where
// a cold start may need load continuation.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {

class WarmStartedStatics {
 public:
  WarmStartedStatics(BoomSpec boom, StaticsModel model, StaticsOptions options = {})
      : boom_(std::move(boom)), model_(model), options_(options) {}

  // Solves `load`; a converged result becomes the next warm start (a failed one does not). The
  // reference stays valid until the next Solve (two slots, no copies).
  const StaticsResult& Solve(const StaticsLoad& load);
  const StaticsResult* last_converged() const { return have_warm_ ? &slot_[warm_] : nullptr; }
  int solves() const { return solves_; }

 private:
  BoomSpec boom_;
  StaticsModel model_;
  StaticsOptions options_;
  StaticsResult slot_[2];
  int warm_ = 0;  // slot holding the last converged result (when have_warm_)
  bool have_warm_ = false;
  int solves_ = 0;
};

// Tendon `tendon` of `load` at each of `tensions` in the given order, warm-started point to
// point; on_point(i, result) sees every point, converged or not, and returns false to stop.
void SweepTension(const BoomSpec& boom, StaticsLoad load, std::size_t tendon,
                  const std::vector<double>& tensions, StaticsModel model,
                  const StaticsOptions& options,
                  const std::function<bool(std::size_t, const StaticsResult&)>& on_point);

}  // namespace cablessail::engine::boom
