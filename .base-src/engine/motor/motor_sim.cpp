// The motor simulation's entry point and inputs (see motor_sim.hpp): mode names, the thesis'
// load, the specs' validation and RunMotor. The model is motor_model.hpp, the stepper loop
// motor_stepper.cpp, the summary motor_summary.cpp (both MotorRun, motor_run.hpp).
#include "engine/motor/motor_sim.hpp"

#include <algorithm>
#include <cmath>

#include "engine/common/named_enum.hpp"
#include "engine/motor/motor_model.hpp"
#include "engine/motor/motor_run.hpp"

namespace cablessail::engine::motor {

namespace {
constexpr NamedEnum<MotorMode, 3> kMotorModeNames({{{MotorMode::kVoltage, "voltage"},
                                                    {MotorMode::kTorque, "torque"},
                                                    {MotorMode::kPosition, "position"}}});
static_assert(kMotorModeNames.IsDense());
}  // namespace

std::optional<MotorMode> ParseMotorMode(std::string_view name) {
  return kMotorModeNames.Parse(name);
}

std::string_view MotorModeName(MotorMode mode) { return kMotorModeNames.Name(mode); }

namespace {

bool Finite(double v) { return std::isfinite(v); }

void Positive(FieldErrors& e, const char* path, double v) {
  if (!Finite(v) || !(v > 0.0)) e.push_back({path, "must be > 0"});
}

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

}  // namespace

FieldErrors MotorLoad::Validate() const {
  FieldErrors e;
  if (!torque_fn_nm) {
    if (torque_poly_nm.empty()) {
      e.push_back({"/torque_poly_nm", "must have at least one coefficient"});
    } else if (!AllFinite(torque_poly_nm)) {
      e.push_back({"/torque_poly_nm", "coefficients must be finite"});
    }
  }
  Positive(e, "/cable_stretch_ratio", cable_stretch_ratio);
  if (!AllFinite(tip_deflection_poly_m)) {
    e.push_back({"/tip_deflection_poly_m", "coefficients must be finite"});
  }
  return e;
}

double MotorLoad::TorqueNm(double x) const {
  const double tl = torque_fn_nm ? torque_fn_nm(x) : detail::Horner(torque_poly_nm, x);
  if (!std::isfinite(tl)) return tl;  // passes through: the run reports a non-finite load
  return cable && (x <= 0.0 || tl < 0.0) ? 0.0 : tl;  // a slack cable pulls nothing
}

MotorLoad ThesisTracBoomLoad() {
  MotorLoad l;
  l.torque_poly_nm = {-1.4047e-4, 0.2985, -0.0414, 0.0037};
  // The fit's data: the statics sweep 0-85 N, whose 85 N end is the thesis' set point 2.4711 rad
  // (§5.5; the cubic gives 85.2 N there).
  l.fitted_range = MotorLoad::Range{0.0, 2.4711, "Eq 5.42, fitted on 0-85 N (0-2.4711 rad)"};
  return l;
}

FieldErrors HardwareLimits::Validate() const {
  FieldErrors e;
  Positive(e, "/safe_current_a", safe_current_a);
  Positive(e, "/regen_continuous_w", regen_continuous_w);
  Positive(e, "/regen_peak_w", regen_peak_w);
  Positive(e, "/supply_power_w", supply_power_w);
  return e;
}

FieldErrors IntegratorOptions::Validate() const {
  FieldErrors e;
  Positive(e, "/relative_tolerance", relative_tolerance);
  if (Finite(relative_tolerance) && relative_tolerance >= 1e-2) {
    e.push_back({"/relative_tolerance", "must be < 0.01"});
  }
  Positive(e, "/absolute_tolerance", absolute_tolerance);
  Positive(e, "/max_step_s", max_step_s);
  Positive(e, "/initial_step_s", initial_step_s);
  if (max_steps < 1) e.push_back({"/max_steps", "must be >= 1"});
  return e;
}

FieldErrors MotorRunSpec::Validate() const {
  FieldErrors e;
  AppendErrors(e, "/motor", motor.Validate());
  AppendErrors(e, "/winch", winch.Validate());
  AppendErrors(e, "/controller", controller.Validate());
  AppendErrors(e, "/load", load.Validate());
  AppendErrors(e, "/limits", limits.Validate());
  AppendErrors(e, "/integrator", integrator.Validate());
  const int mode_value = static_cast<int>(mode);
  const bool known_mode = mode_value >= 0 && mode_value <= 2;
  if (!known_mode) e.push_back({"/mode", "must be one of voltage, torque, position"});
  if (ideal_motor && mode != MotorMode::kVoltage) {
    e.push_back({"/ideal_motor", "is only available in voltage mode"});
  }
  if (!Finite(setpoint.position_rad)) e.push_back({"/setpoint/position_rad", "must be finite"});
  if (!Finite(setpoint.current_a)) e.push_back({"/setpoint/current_a", "must be finite"});
  if (!Finite(setpoint.voltage_d_v)) e.push_back({"/setpoint/voltage_d_v", "must be finite"});
  if (!Finite(setpoint.voltage_q_v)) e.push_back({"/setpoint/voltage_q_v", "must be finite"});
  if (!Finite(initial_position_rad)) e.push_back({"/initial_position_rad", "must be finite"});
  if (!Finite(initial_velocity_rad_s)) e.push_back({"/initial_velocity_rad_s", "must be finite"});
  Positive(e, "/duration_s", duration_s);
  if (Finite(duration_s) && duration_s > 3600.0) e.push_back({"/duration_s", "must be <= 3600"});
  Positive(e, "/output_dt_s", output_dt_s);
  if (Finite(duration_s) && Finite(output_dt_s) && duration_s > 0 && output_dt_s > 0) {
    if (output_dt_s > duration_s) e.push_back({"/output_dt_s", "must be <= duration_s"});
    if (duration_s / output_dt_s > kMaxOutputSamples) {
      e.push_back({"/output_dt_s", "gives more than " +
                                       std::to_string(static_cast<long>(kMaxOutputSamples)) +
                                       " output samples (duration_s / output_dt_s); use a "
                                       "larger step"});
    }
  }
  if (!Finite(settling_band_fraction) || !(settling_band_fraction > 0.0) ||
      settling_band_fraction >= 1.0) {
    e.push_back({"/settling_band_fraction", "must be in (0, 1)"});
  }
  return e;
}

MotorRunResult RunMotor(const MotorRunSpec& spec, const ProgressCallback& progress,
                        FieldErrors* errors) {
  FieldErrors e = spec.Validate();
  if (!e.empty()) {
    MotorRunResult res;
    res.verdict.message = "invalid spec: " + e.front().path + " " + e.front().message;
    if (errors) *errors = std::move(e);
    return res;
  }
  return detail::MotorRun(spec, progress).Run();
}

}  // namespace cablessail::engine::motor
