// The motor's load from a boom (thesis §5.6): a statics sweep of one direct tendon over the given
// tensions, warm-started point to point, fitted into the load polynomials of motor_load.hpp
// (Tl(p), Eq 5.53, and x1(Tl), Eq 5.54). The only motor file that knows booms: the motor
// simulation itself takes a MotorLoad and stays independent of the statics models.
#pragma once

#include <optional>
#include <vector>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/motor/motor_load.hpp"
#include "engine/motor/motor_sim.hpp"

namespace cablessail::engine::motor {

struct BoomLoadSpec {
  boom::BoomSpec boom;
  boom::StaticsModel model = boom::StaticsModel::kCcsub;
  std::vector<double> tensions_n;  // any order; swept ascending
  double winch_radius_m = 0;
  int order = 6;
  double cable_stretch_ratio = 1.0;  // η, set on the fitted load
};

struct BoomLoad {
  BoomSweep sweep;             // the converged points, ascending tension
  std::optional<LoadFit> fit;  // set when every point converged and the fit succeeded
  Verdict verdict;             // not converged: names the tension that failed, or the fit's error
};

BoomLoad LoadFromBoomStatics(const BoomLoadSpec& spec);

// motor_run as one call: with `boom_load`, its statics sweep and fit become the run's load (the
// spec's load is replaced, η taken from the BoomLoadSpec); then RunMotor. A sweep or fit that
// fails leaves `load_verdict` not converged and runs nothing.
struct MotorJobResult {
  MotorRunResult run;
  MotorLoad load;                   // the load the run used
  std::optional<LoadFit> load_fit;  // with a boom load
  Verdict load_verdict{true, 0, 0.0, "load given"};
};
MotorJobResult RunMotorWithLoad(const MotorRunSpec& spec,
                                const std::optional<BoomLoadSpec>& boom_load,
                                const ProgressCallback& progress = {},
                                FieldErrors* errors = nullptr);

}  // namespace cablessail::engine::motor
