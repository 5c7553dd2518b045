#include "engine/motor/controller_design.hpp"

#include <cmath>

namespace cablessail::engine::motor {

namespace {

// 2·|N|² − |D|² of Eq 5.35 divided by L², with Kp = 2·L·x − R, Ki = L·x² (ζ = 1, ωn = x).
// Zero where the closed-loop magnitude at ωc is exactly 1/√2.
double Minus3dBResidual(double x, double r, double l, double wc) {
  const double kp_over_l = 2.0 * x - r / l;
  const double num = kp_over_l * kp_over_l * wc * wc + x * x * x * x;
  const double den = (x * x + wc * wc) * (x * x + wc * wc);
  return 2.0 * num - den;
}

}  // namespace

GainDesign CurrentPiCriticallyDamped3dB(double resistance_ohm, double inductance_h,
                                        double bandwidth_rad_s) {
  GainDesign out;
  const double r = resistance_ohm, l = inductance_h, wc = bandwidth_rad_s;
  if (!(r > 0.0 && l > 0.0 && wc > 0.0) || !std::isfinite(r + l + wc)) {
    out.verdict.message = "resistance, inductance and bandwidth must be finite and > 0";
    return out;
  }
  // Kp ≥ 0 needs ωn ≥ R/(2L). Scan upward geometrically for the first sign change, then bisect.
  double lo = r / (2.0 * l);
  double g_lo = Minus3dBResidual(lo, r, l, wc);
  if (g_lo >= 0.0) {
    out.verdict.message =
        "bandwidth too low for a critically damped PI with Kp >= 0 (the plant alone is faster)";
    return out;
  }
  double hi = lo;
  bool bracketed = false;
  for (int k = 0; k < 400; ++k) {
    hi = lo * 1.05;
    const double g_hi = Minus3dBResidual(hi, r, l, wc);
    if (g_hi >= 0.0) {
      bracketed = true;
      break;
    }
    lo = hi;
  }
  if (!bracketed) {
    out.verdict.message = "no -3 dB crossing found";
    return out;
  }
  int it = 0;
  for (; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (Minus3dBResidual(mid, r, l, wc) < 0.0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double wn = 0.5 * (lo + hi);
  out.natural_frequency_rad_s = wn;
  out.gains.kp = 2.0 * l * wn - r;
  out.gains.ki = l * wn * wn;
  out.verdict.converged = true;
  out.verdict.iterations = it;
  out.verdict.residual = Minus3dBResidual(wn, r, l, wc);
  out.verdict.message = "zeta = 1, -3 dB at the bandwidth (thesis Eq 5.34-5.37)";
  return out;
}

PiGains CurrentPiOdriveRule(double resistance_ohm, double inductance_h, double bandwidth_rad_s) {
  return {inductance_h * bandwidth_rad_s, resistance_ohm * bandwidth_rad_s};
}

double PositionGainFromOdrive(double pos_gain_rev_s_per_rev) { return pos_gain_rev_s_per_rev; }

double VelocityGainFromOdrive(double vel_gain_nm_per_rev_s, double torque_constant_nm_per_a) {
  return vel_gain_nm_per_rev_s / (2.0 * kPi) / torque_constant_nm_per_a;
}

double VelocityIntegratorGainFromOdrive(double vel_integrator_gain_nm_per_rev,
                                        double torque_constant_nm_per_a) {
  return vel_integrator_gain_nm_per_rev / (2.0 * kPi) / torque_constant_nm_per_a;
}

PiGains InputFilterGains(double bandwidth_rad_s, FilterBandwidth definition) {
  double wn = bandwidth_rad_s;
  // |ωn²/(s + ωn)²| = 1/√2 at ωc ⇔ ωn² + ωc² = √2·ωn².
  if (definition == FilterBandwidth::kMinus3dB)
    wn = bandwidth_rad_s / std::sqrt(std::sqrt(2.0) - 1.0);
  return {2.0 * wn, wn * wn};
}

FieldErrors ControllerParams::Validate() const {
  FieldErrors e;
  auto nonneg = [&e](const char* path, double v) {
    if (!std::isfinite(v) || v < 0.0) e.push_back({path, "must be >= 0"});
  };
  auto pos = [&e](const char* path, double v) {
    if (!std::isfinite(v) || !(v > 0.0)) e.push_back({path, "must be > 0"});
  };
  nonneg("/current_d/kp", current_d.kp);
  nonneg("/current_d/ki", current_d.ki);
  nonneg("/current_q/kp", current_q.kp);
  nonneg("/current_q/ki", current_q.ki);
  nonneg("/velocity_kp_a_per_rad_s", velocity_kp_a_per_rad_s);
  nonneg("/velocity_ki_a_per_rad", velocity_ki_a_per_rad);
  nonneg("/position_kp_per_s", position_kp_per_s);
  if (input_filter_enabled) {
    pos("/input_filter/kp", input_filter.kp);
    pos("/input_filter/ki", input_filter.ki);
  }
  pos("/current_limit_a", current_limit_a);
  if (velocity_limit_rad_s) pos("/velocity_limit_rad_s", *velocity_limit_rad_s);
  if (voltage_limit_v) pos("/voltage_limit_v", *voltage_limit_v);
  if (timing != ControlTiming::kContinuous && timing != ControlTiming::kOdriveDiscrete) {
    e.push_back({"/timing", "must be continuous or odrive_discrete"});
  }
  if (timing == ControlTiming::kOdriveDiscrete) {
    pos("/sample_time_s", sample_time_s);
    if (std::isfinite(sample_time_s) && sample_time_s > 1e-2) {
      e.push_back({"/sample_time_s", "must be <= 0.01"});
    }
  }
  return e;
}

ControllerParams ThesisController(const MotorParams& motor) {
  ControllerParams c;
  const GainDesign d =
      CurrentPiCriticallyDamped3dB(motor.resistance_ohm, motor.inductance_d_h, 1000.0);
  const GainDesign q =
      CurrentPiCriticallyDamped3dB(motor.resistance_ohm, motor.inductance_q_h, 1000.0);
  c.current_d = d.gains;
  c.current_q = q.gains;
  c.current_design = "critically damped, -3 dB at 1000 rad/s (thesis Eq 5.34-5.37)";
  const double kt = motor.torque_constant_nm_per_a;
  c.position_kp_per_s = PositionGainFromOdrive(35.0);
  c.velocity_kp_a_per_rad_s = VelocityGainFromOdrive(0.4, kt);
  c.velocity_ki_a_per_rad = VelocityIntegratorGainFromOdrive(4.0, kt);
  c.input_filter_enabled = true;
  c.input_filter = InputFilterGains(2.0, FilterBandwidth::kNaturalFrequency);
  c.current_limit_a = motor.max_current_a;
  return c;
}

}  // namespace cablessail::engine::motor
