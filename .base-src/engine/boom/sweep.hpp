// Warm-started statics: successive solves of one boom, each seeded by the last converged result.
// This is the continuation every tension sweep uses (boom_statics' tension_sweep, the motor_run
// boom load, fk_poly, prototype_compare, the nn_fk data set chains and the mission check): solving
// tensions in ascending order from the previous shape converges in a few Newton iterations where
// a cold start may need load continuation.
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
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

// The tension_sweep kind: one tendon's tension swept over `tensions_n` (in ascending order) for
// every statics model x cable radius, each sweep warm-started point to point (SweepTension).
struct TensionGridSpec {
  BoomSpec boom;  // its cable_radius_m is replaced by each of cable_radii_m
  TendonSpec tendon;
  std::vector<StaticsModel> models;
  std::vector<double> cable_radii_m;  // empty: the boom's own
  std::vector<double> tensions_n;     // any order; swept ascending
};
struct TensionGridPoint {
  double tension_n = 0.0;
  bool converged = false;
  double cable_displacement_m = 0.0, tip_deflection_m = 0.0;  // converged only
  std::array<double, 7> pose{};                               // TipPose::AsPoseVector
};
struct TensionGridSweep {
  std::size_t model = 0;  // index into TensionGridSpec::models
  double cable_radius_m = 0.0;
  std::vector<TensionGridPoint> points;  // ascending tension
  int converged_points = 0;
  std::optional<std::string> first_failure;  // "at T N: <the statics' message>"
};
struct TensionGridResult {
  std::vector<TensionGridSweep> sweeps;  // models outer, radii inner
  std::vector<double> tensions_n;        // ascending
  long total_points = 0, converged_points = 0;
};
// After every point: points done of `total`, in the sweep of model `model` at `cable_radius_m`.
struct TensionGridProgress {
  long done = 0, total = 0;
  std::size_t model = 0;
  double cable_radius_m = 0.0;
};
// Throws Cancelled when on_point returns false.
TensionGridResult SweepTensionGrid(
    const TensionGridSpec& spec,
    const std::function<bool(const TensionGridProgress&)>& on_point = {});

}  // namespace cablessail::engine::boom
