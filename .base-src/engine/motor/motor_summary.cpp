// The motor run's summary (see motor_run.hpp): final state, settling time, energy balance,
// linear stability about the target, hardware limits, warnings and the one-line text.
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <limits>

#include "engine/motor/motor_run.hpp"

namespace cablessail::engine::motor::detail {

std::string Format(const char* fmt, double a) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
}

namespace {

// Warns when the run's cable positions leave the load's fitted range (extrapolated polynomial)
// or fall to zero stretch (slack cable: no tension).
void AppendLoadRangeWarnings(const MotorLoad& load, const std::vector<MotorSample>& series,
                             std::vector<std::string>& warnings) {
  if (series.empty()) return;
  double lo = series.front().position_rad, hi = lo;
  for (const auto& p : series) {
    lo = std::min(lo, p.position_rad);
    hi = std::max(hi, p.position_rad);
  }
  lo *= load.cable_stretch_ratio;
  hi *= load.cable_stretch_ratio;
  char buf[400];
  if (load.cable && lo < 0.0) {
    std::snprintf(buf, sizeof buf,
                  "the cable position falls to %.6g rad, below zero stretch: the cable is slack "
                  "there (no tension; a cable cannot push)",
                  lo);
    warnings.emplace_back(buf);
  }
  if (!load.fitted_range) return;
  const auto& r = *load.fitted_range;
  const double tol = 1e-3 * std::max(1e-12, r.max_rad - r.min_rad);
  if (hi > r.max_rad + tol || std::max(lo, 0.0) < r.min_rad - tol) {
    std::snprintf(buf, sizeof buf,
                  "the run reaches cable positions %.6g to %.6g rad, outside the load's fitted "
                  "range %.6g to %.6g rad (%s): the load there is extrapolated",
                  lo, hi, r.min_rad, r.max_rad, r.source.c_str());
    warnings.emplace_back(buf);
  }
}

// Jacobian eigenvalues of the continuous-time slip-phase model about `y` (states in `idx`).
LinearStability Linearise(const Model& model, const State& y, const std::vector<int>& idx) {
  LinearStability s;
  const int n = static_cast<int>(idx.size());
  Eigen::MatrixXd a(n, n);
  const Phase ph{false, 1};
  for (int c = 0; c < n; ++c) {
    const double d = 1e-6 * std::max(1.0, std::abs(y[idx[c]]));
    State yp = y, ym = y, fp, fm;
    yp[idx[c]] += d;
    ym[idx[c]] -= d;
    model.Rhs(yp, ph, fp);
    model.Rhs(ym, ph, fm);
    for (int r = 0; r < n; ++r) a(r, c) = (fp[idx[r]] - fm[idx[r]]) / (2.0 * d);
  }
  if (!a.allFinite()) {
    s.note = "linearisation not finite";
    return s;
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(a, false);
  if (es.info() != Eigen::Success) {
    s.note = "eigenvalue solve failed";
    return s;
  }
  s.computed = true;
  s.max_real_part_per_s = es.eigenvalues().real().maxCoeff();
  // A pure integrator of position (torque/voltage modes with a flat load) gives a zero
  // eigenvalue; call it stable only when every pole is strictly in the left half plane.
  s.stable = s.max_real_part_per_s < -1e-9;
  s.note = "continuous-time linearisation about the target, slipping (Coulomb term constant)";
  return s;
}

}  // namespace

void MotorRun::Finish() {
  const MotorSample last = MakeSample(t_, y_);
  sum_.final_position_rad = last.position_rad;
  sum_.final_velocity_rad_s = last.velocity_rad_s;
  sum_.final_id_a = last.id_a;
  sum_.final_iq_a = last.iq_a;
  sum_.final_load_torque_nm = last.load_torque_nm;
  sum_.final_torque_nm = last.torque_nm;
  sum_.stuck_at_end = ph_.stuck;
  const bool position_mode = spec_.mode == MotorMode::kPosition;
  sum_.target_position_rad = position_mode ? spec_.setpoint.position_rad : last.position_rad;
  sum_.final_position_error_rad =
      position_mode ? spec_.setpoint.position_rad - last.position_rad : 0.0;
  Settling();
  Energy();
  sum_.rhs_evaluations = model_.evaluations();
  sum_.stability = Stability();
  if (model_.discrete()) sum_.stability.note += " (discrete sampling not included)";
  res_.limits = {lim_current_.check, lim_regen_cont_.check, lim_regen_peak_.check,
                 lim_supply_.check};
  for (LimitCheck& c : res_.limits) c.excess = c.exceeded ? c.peak - c.limit : 0.0;
  if (!failed_) {
    res_.verdict.converged = true;
    res_.verdict.message = "reached the end of the run";
  }
  res_.verdict.iterations =
      static_cast<int>(std::min<long>(sum_.steps, std::numeric_limits<int>::max()));
  res_.verdict.residual = sum_.energy.balance_relative;
  Warnings();
  res_.summary_text = SummaryText();
}

void MotorRun::Settling() {
  if (track_band_) {
    if (inside_after_outside_) sum_.settling_time_s = last_outside_s_ < 0.0 ? 0.0 : first_inside_s_;
    return;
  }
  const double band_final =
      std::max(spec_.settling_band_fraction *
                   std::abs(sum_.target_position_rad - spec_.initial_position_rad),
               kMinSettlingBandRad);
  std::optional<double> settle = 0.0;
  const auto& series = res_.series;
  for (size_t i = 0; i < series.size(); ++i) {
    if (std::abs(series[i].position_rad - sum_.target_position_rad) > band_final) {
      settle = i + 1 < series.size() ? std::optional<double>(series[i + 1].t_s) : std::nullopt;
    }
  }
  sum_.settling_time_s = settle;
}

void MotorRun::Energy() {
  MotorEnergy& e = sum_.energy;
  e.input_j = y_[kEin];
  e.copper_loss_j = y_[kEloss];
  e.mechanical_j = y_[kEmech];
  e.friction_j = y_[kEfric];
  e.load_work_j = y_[kEload];
  if (!model_.ideal()) {
    e.magnetic_change_j = model_.MagneticEnergy(y_) - model_.MagneticEnergy(y_start_);
    const double w1 = ph_.stuck ? 0.0 : y_[kOmega];
    e.kinetic_change_j = 0.5 * model_.inertia() * (w1 * w1 - y_start_[kOmega] * y_start_[kOmega]);
  }
  e.balance_residual_j = e.input_j - (e.copper_loss_j + e.magnetic_change_j + e.friction_j +
                                      e.load_work_j + e.kinetic_change_j);
  const double scale = std::max({std::abs(e.input_j), std::abs(e.copper_loss_j),
                                 std::abs(e.mechanical_j), std::abs(e.load_work_j), 1e-300});
  e.balance_relative = std::abs(e.balance_residual_j) / scale;
}

LinearStability MotorRun::Stability() const {
  State ye = y_;
  std::vector<int> idx;
  if (model_.ideal()) {
    idx = {kTheta};
  } else {
    idx = {kTheta, kOmega, kId, kIq};
    if (spec_.mode != MotorMode::kVoltage) idx.insert(idx.end(), {kXd, kXq});
    if (spec_.mode == MotorMode::kPosition) {
      const double iq =
          model_.LoadTorque(spec_.setpoint.position_rad) / spec_.motor.torque_constant_nm_per_a;
      ye = State{};
      ye[kTheta] = spec_.setpoint.position_rad;
      ye[kIq] = iq;
      ye[kXq] = spec_.motor.resistance_ohm * iq;
      ye[kXw] = iq;
      ye[kPf] = spec_.setpoint.position_rad;
      idx.push_back(kXw);
      if (spec_.controller.input_filter_enabled) idx.insert(idx.end(), {kPf, kVf});
    } else {
      ye[kOmega] = 0.0;
    }
  }
  // Linearise with the continuous controller even when the run used the discrete loop.
  MotorRunSpec cont = spec_;
  cont.controller.timing = ControlTiming::kContinuous;
  const Model lin(cont);
  return Linearise(lin, ye, idx);
}

void MotorRun::Warnings() {
  auto& w = res_.warnings;
  if (spec_.mode == MotorMode::kTorque &&
      std::abs(spec_.setpoint.current_a) > spec_.controller.current_limit_a) {
    w.push_back("the current set point is above the current limit and was clamped to " +
                Format("%.6g A", spec_.controller.current_limit_a));
  }
  if (spec_.mode == MotorMode::kVoltage && !spec_.ideal_motor) {
    const double vlim = spec_.controller.voltage_limit_v ? *spec_.controller.voltage_limit_v
                                                         : spec_.motor.MaxPhaseVoltageV();
    if (std::hypot(spec_.setpoint.voltage_d_v, spec_.setpoint.voltage_q_v) > vlim) {
      w.push_back("the voltage set point is above the voltage limit and was scaled to " +
                  Format("%.6g V", vlim));
    }
  }
  AppendLoadRangeWarnings(spec_.load, res_.series, w);
  if (sum_.stick_events + sum_.breakaway_events >= kMaxFrictionEvents) {
    w.push_back("friction event budget exhausted; friction handled without events after that");
  }
  if (sum_.stability.computed && !sum_.stability.stable) {
    w.push_back(Format("the linearised closed loop is not stable (largest pole real part %.4g 1/s)",
                       sum_.stability.max_real_part_per_s));
  }
  if (!spec_.winch.InertiaFromGeometry() && spec_.winch.InertiaKgM2() > 1e-3) {
    w.push_back("the winch inertia was set to " + Format("%.6g", spec_.winch.InertiaKgM2()) +
                " kg m^2, far above what a 12.91 g, 0.25 in winch can have (the thesis' "
                "printed 0.66164 reads as kg mm^2)");
  }
}

std::string MotorRun::SummaryText() const {
  std::string s = std::string(MotorModeName(spec_.mode)) + " mode";
  if (model_.ideal()) s += " (ideal motor)";
  if (model_.discrete()) s += ", ODrive discrete loop";
  s += Format(", %.6g s", t_) + ": final position " + Format("%.6g rad", sum_.final_position_rad);
  if (spec_.mode == MotorMode::kPosition)
    s += Format(" (error %.3g rad)", sum_.final_position_error_rad);
  s +=
      sum_.settling_time_s ? Format(", settled at %.4g s", *sum_.settling_time_s) : ", not settled";
  s += Format("; peak current %.4g A", sum_.peak_current_a) +
       Format(", final iq %.4g A", sum_.final_iq_a) +
       Format("; peak mechanical power %.4g W", sum_.peak_mech_power_w) +
       Format(", peak copper loss %.4g W", sum_.peak_loss_power_w);
  for (const LimitCheck& c : res_.limits) {
    if (c.exceeded) {
      s += "; exceeds " + c.name + " " + Format("%.4g ", c.limit) + c.unit + " from " +
           Format("%.4g s", c.first_exceeded_s) + " by " + Format("%.4g ", c.excess) + c.unit;
    }
  }
  if (!res_.verdict.converged) s += "; FAILED: " + res_.verdict.message;
  for (const std::string& w : res_.warnings) s += "; warning: " + w;
  return s;
}

}  // namespace cablessail::engine::motor::detail
