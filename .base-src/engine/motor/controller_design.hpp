// Gains for ODrive's cascaded position / velocity / current controller (thesis §5.4, Fig 5.6).
//
// Current loop (Eq 5.32–5.37), designed at ωe = 0: plant L·di/dt + R·i = v, PI v = Kp·e + Ki·∫e,
//   closed loop I/Ir = (Kp·s + Ki) / (L·s² + (Kp + R)·s + Ki)                       (Eq 5.34)
//   critically damped: ζ = (Kp + R)/(2·L·ωn) = 1, ωn = √(Ki/L)                   (Eq 5.36–5.37)
//   and |I/Ir|(jωc) = 1/√2 at the requested bandwidth ωc                             (Eq 5.35).
//   ODrive's firmware instead sets Kp = L·bw, Ki = R·bw (cancels the plant pole: I/Ir = bw/(s+bw)).
// Velocity PI (Eq 5.40) iq_ref = Kp,ω·(ωr − ω) + Ki,ω·∫(ωr − ω) [A, rad/s]; position P (Eq 5.41)
//   ωr = Kp,p·(pr − p) [rad/s, rad]. ODrive units: pos_gain (rev/s)/rev = 1/s unchanged;
//   vel_gain N·m/(rev/s) → A/(rad/s) divides by 2π and by KT (same for vel_integrator_gain).
// Input filter (Eq 5.47–5.52), critically damped second order
//   p/pr = Ki,r / (s² + Kp,r·s + Ki,r), Kp,r = 2·ωn, Ki,r = ωn²,
//   bandwidth read as ωn (default) or as the −3 dB frequency (ωn = ωc / √(√2 − 1)).
// Discrete ODrive loop: Ts = 125 µs, integrators as Riemann sums, Kd_i = Ki·Ts (Eq 5.23–5.31).
#pragma once

#include <optional>
#include <string>

#include "engine/common/status.hpp"
#include "engine/motor/motor_params.hpp"

namespace cablessail::engine::motor {

// A PI gain pair; units given where it is used.
struct PiGains {
  double kp = 0.0;
  double ki = 0.0;
};

struct GainDesign {
  PiGains gains;
  double natural_frequency_rad_s = 0.0;  // ωn of the design (0 for the ODrive firmware rule)
  Verdict verdict;                       // converged = the design exists
};

// Thesis design (Eq 5.34–5.37): ζ = 1 and −3 dB at `bandwidth_rad_s`. Kp [V/A], Ki [V/(A·s)].
// Fails when no critically damped PI with Kp ≥ 0 reaches that bandwidth.
GainDesign CurrentPiCriticallyDamped3dB(double resistance_ohm, double inductance_h,
                                        double bandwidth_rad_s);
// ODrive firmware rule: Kp = L·bw [V/A], Ki = R·bw [V/(A·s)].
PiGains CurrentPiOdriveRule(double resistance_ohm, double inductance_h, double bandwidth_rad_s);

// ODrive unit conversions (thesis §5.4).
double PositionGainFromOdrive(double pos_gain_rev_s_per_rev);  // → 1/s
double VelocityGainFromOdrive(double vel_gain_nm_per_rev_s,
                              double torque_constant_nm_per_a);  // → A/(rad/s)
double VelocityIntegratorGainFromOdrive(double vel_integrator_gain_nm_per_rev,
                                        double torque_constant_nm_per_a);  // → A/rad

// Eq 5.31: discrete integral gain of ODrive's Riemann-sum integrator, Kd_i = Ki·Ts.
inline double DiscreteIntegralGain(double ki, double sample_time_s) { return ki * sample_time_s; }

enum class FilterBandwidth { kNaturalFrequency, kMinus3dB };
// Input filter gains: kp [1/s] = 2·ωn, ki [1/s²] = ωn².
PiGains InputFilterGains(double bandwidth_rad_s, FilterBandwidth definition);

enum class ControlTiming {
  kContinuous,     // controllers as continuous-time ODEs (as the thesis simulates)
  kOdriveDiscrete  // controller sampled every sample_time_s, zero-order hold on the voltages
};

struct ControllerParams {
  PiGains current_d;  // kp [V/A], ki [V/(A·s)]
  PiGains current_q;  // kp [V/A], ki [V/(A·s)]
  double velocity_kp_a_per_rad_s = 0.0;
  double velocity_ki_a_per_rad = 0.0;  // A/(rad/s)/s
  double position_kp_per_s = 0.0;
  bool input_filter_enabled = true;  // position mode: filter the set point (ODrive filtered pos)
  PiGains input_filter;              // kp [1/s], ki [1/s²]
  double current_limit_a = 70.0;     // |iq_ref|, |id_ref| clamp
  std::optional<double> velocity_limit_rad_s;  // |ωr| clamp (none if unset)
  std::optional<double> voltage_limit_v;  // |v_dq| clamp; unset: motor V_LL,pk/√3 (phase peak)
  ControlTiming timing = ControlTiming::kContinuous;
  double sample_time_s = 125e-6;  // ODrive current-loop period (discrete timing only)
  std::string current_design;     // how the current gains were chosen (provenance)
  FieldErrors Validate() const;
};

// The thesis' controller (§5.4): current PI by the 3 dB critically damped design at 1000 rad/s,
// pos_gain 35 (rev/s)/rev, vel_gain 0.4 N·m/(rev/s), vel_integrator_gain 4 N·m/rev, input filter
// ωn = 2 rad/s (natural-frequency definition), current limit = motor max current.
ControllerParams ThesisController(const MotorParams& motor);

}  // namespace cablessail::engine::motor
