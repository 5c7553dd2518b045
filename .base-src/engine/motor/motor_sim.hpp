// Time simulation of the ODrive D6374 winding the cable (thesis §5.2–5.5).
//
// Plant, rotor dq frame, amplitude-invariant scaling (see motor_params.hpp), SI units:
//   Ld·did/dt = vd − Rs·id + ωe·Lq·iq                                 (Eq 5.14, 5.17)
//   Lq·diq/dt = vq − Rs·iq − ωe·Ld·id − ωe·λpm                        (Eq 5.15, 5.16, 5.18)
//   Te = (3/2)·p·(λpm·iq + (Ld − Lq)·id·iq),  ωe = p·ωm               (Eq 5.19, 5.22)
//   J·dωm/dt = Te − Tl(η·θ) − Bf,  dθ/dt = ωm,  J = J_rotor + J_winch  (Eq 5.20)
//   Bf (Eq 5.21): slipping Bv·ω + Bc·sign(ω); at rest the friction holds Te − Tl while
//   |Te − Tl| < Bs,max (stick), else the motor breaks away in the direction of Te − Tl.
// Friction is handled as events: a slip phase has a fixed direction s = ±1 and a smooth right-hand
// side; the zero-speed crossing is located (false position on the step size), ω is set to 0 and
// the torque test decides stick or breakaway in either direction; a stick phase freezes θ, ω = 0
// and ends when |Te − Tl| reaches Bs,max (located the same way). No smoothing, no sign(ω) chatter.
// Load (Eq 5.42 or a boom fit): Tl = Σ c_k·x^k [N·m] with cable position x = η·θ (Eq 5.55);
//   cable tension = Tl / winch radius (Eq 5.45).
// Power: input (3/2)(vd·id + vq·iq), copper loss (3/2)·Rs·(id² + iq²), mechanical Te·ω; stored
//   magnetic (3/2)·½·(Ld·id² + Lq·iq²), kinetic ½·J·ω². Input = loss + d(magnetic)/dt + Te·ω and
//   Te·ω = d(kinetic)/dt + Bf·ω + Tl·ω, accumulated as quadratures of the same integrator.
// Integrator: Dormand–Prince 5(4), adaptive, steps land on output times and (discrete timing) on
// controller ticks. Controllers: see controller_design.hpp (Eq 5.23–5.41, 5.47–5.52).
// Voltage mode with ideal_motor (thesis' first run, Eq 5.43–5.45): L = 0, J = 0, no friction,
//   so iq = Tl/KT, id = vd/Rs and ω = (vq − Rs·iq)/((2/3)·KT); only θ is integrated.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/motor/controller_design.hpp"
#include "engine/motor/motor_params.hpp"

namespace cablessail::engine::motor {

enum class MotorMode { kVoltage, kTorque, kPosition };
std::optional<MotorMode> ParseMotorMode(
    std::string_view name);  // "voltage" | "torque" | "position"
std::string_view MotorModeName(MotorMode mode);

// Load torque on the motor shaft as a function of cable position x = η·θ [rad].
// A cable load (`cable`, the default: Eq 5.42, boom fits) cannot push: at x <= 0 (no stretch) it
// is slack and Tl = 0, and Tl = max(0, poly(x)) above (the fitted polynomials are not exactly 0
// at 0), so the tension Tl / winch radius is >= 0. `cable = false` takes the torque as given
// (a generic shaft load of either sign, e.g. a constant torque).
struct MotorLoad {
  std::vector<double> torque_poly_nm;  // ascending: Tl = c0 + c1·x + c2·x² + … [N·m]
  // Optional callable Tl(x) [N·m]; used instead of the polynomial when set.
  std::function<double(double cable_position_rad)> torque_fn_nm;
  double cable_stretch_ratio = 1.0;  // η (Table 5.9); 1 = inextensible cable
  // Optional end-effector deflection as a polynomial in the load torque (Eq 5.54), ascending [m].
  std::vector<double> tip_deflection_poly_m;
  // The cable positions x [rad] the load was fitted on, when known; a run that leaves them is
  // warned about (the polynomial is extrapolated there).
  struct Range {
    double min_rad = 0.0, max_rad = 0.0;
    std::string source;  // what was fitted, e.g. "Eq 5.42, 0-85 N"
  };
  std::optional<Range> fitted_range;
  bool cable = true;
  double TorqueNm(double cable_position_rad) const;  // with slack for a cable, as above
  FieldErrors Validate() const;
};
// Eq 5.42 (Solar Cruiser TRAC boom, 0–85 N): Tl = 0.0037p³ − 0.0414p² + 0.2985p − 1.4047e-4,
// fitted range x in [0, 2.4711] rad (0-85 N on the thesis winch; 2.4711 rad is the thesis' set
// point for 85 N).
MotorLoad ThesisTracBoomLoad();

// Prototype hardware ratings (thesis §4.3). Checked at every accepted step: current is |i_dq|
// (amplitude-invariant phase peak); regenerated power is max(0, −input power) at the motor
// terminals (inverter losses ignored) and compared instantaneously with both the continuous and the
// peak rating (time_exceeded_s says for how long); supply power is the input power.
struct HardwareLimits {
  double safe_current_a = 7.0;       // SureStep clamp rating / safe motor current, |i_dq|
  double regen_continuous_w = 50.0;  // regenerated power (−input power) continuous rating
  double regen_peak_w = 800.0;       // regenerated power peak rating
  double supply_power_w = 600.0;     // Mean Well LRS-600-24 supply, input power
  FieldErrors Validate() const;
};

struct MotorSetpoint {
  double position_rad = 0.0;  // position mode: motor position set point
  double current_a = 0.0;     // torque mode: iq set point (id set point 0)
  double voltage_d_v = 0.0;   // voltage mode: constant vd
  double voltage_q_v = 0.0;   // voltage mode: constant vq
};

struct IntegratorOptions {
  double relative_tolerance = 1e-8;
  double absolute_tolerance = 1e-9;  // on rad, rad/s, A, V states alike
  double max_step_s = 5e-3;
  double initial_step_s = 1e-6;
  long max_steps = 20'000'000;
  FieldErrors Validate() const;
};

// The most output samples a run returns (duration_s / output_dt_s): one limit, for the engine and
// the motor_run kind.
inline constexpr double kMaxOutputSamples = 200000;

struct MotorRunSpec {
  MotorParams motor = OdriveD6374();
  WinchParams winch = ThesisWinch();
  // Thesis gains for the D6374 preset; rebuild with ThesisController(motor) for another motor.
  ControllerParams controller = ThesisController(OdriveD6374());
  MotorMode mode = MotorMode::kPosition;
  MotorSetpoint setpoint;
  bool ideal_motor = false;  // voltage mode only
  MotorLoad load = ThesisTracBoomLoad();
  HardwareLimits limits;
  double initial_position_rad = 0.0;
  double initial_velocity_rad_s = 0.0;
  double duration_s = 15.0;
  double output_dt_s = 0.01;
  double settling_band_fraction = 0.02;  // of |target − initial position|
  IntegratorOptions integrator;
  FieldErrors Validate() const;
};

struct MotorSample {
  double t_s = 0, position_rad = 0, velocity_rad_s = 0, id_a = 0, iq_a = 0, vd_v = 0, vq_v = 0;
  double torque_nm = 0, load_torque_nm = 0, friction_torque_nm = 0, cable_tension_n = 0;
  double mech_power_w = 0, loss_power_w = 0, input_power_w = 0;
  std::optional<double> tip_deflection_m;
  bool stuck = false;  // friction holds the rotor (stick phase)
};

// One hardware rating and how a run compares with it.
struct LimitCheck {
  std::string name;  // "safe_current", "regen_continuous", "regen_peak", "supply_power"
  std::string unit;  // "A" or "W"
  double limit = 0;
  double peak = 0;  // largest value seen (regen: power returned to the supply)
  double peak_time_s = 0;
  bool exceeded = false;
  double first_exceeded_s = 0;  // valid if exceeded
  double time_exceeded_s = 0;   // total time above the limit
  double excess = 0;            // peak − limit (if exceeded)
};

struct MotorEnergy {
  double input_j = 0;            // ∫(3/2)(vd·id + vq·iq) dt
  double copper_loss_j = 0;      // ∫(3/2)Rs(id² + iq²) dt
  double mechanical_j = 0;       // ∫Te·ω dt
  double friction_j = 0;         // ∫Bf·ω dt
  double load_work_j = 0;        // ∫Tl·ω dt
  double magnetic_change_j = 0;  // Δ (3/2)·½(Ld id² + Lq iq²)
  double kinetic_change_j = 0;   // Δ ½Jω²
  // input − (loss + magnetic + friction + load + kinetic), and that over max(|terms|).
  double balance_residual_j = 0;
  double balance_relative = 0;
};

// Linearised closed loop about the target equilibrium (slip phase, continuous-time controller).
struct LinearStability {
  bool computed = false;
  bool stable = false;
  double max_real_part_per_s = 0;  // largest eigenvalue real part [1/s]
  std::string note;
};

struct MotorRunSummary {
  double final_position_rad = 0, final_velocity_rad_s = 0, final_id_a = 0, final_iq_a = 0;
  double final_load_torque_nm = 0, final_torque_nm = 0;
  double target_position_rad = 0;       // set point (position mode) or final position
  double final_position_error_rad = 0;  // target − final (position mode), else 0
  // First time after which θ stays within settling_band_fraction·|target − θ0| of the target:
  // position mode checks every accepted step against the set point; torque and voltage modes
  // settle toward their final position, checked on the output samples. Unset: outside at the end.
  std::optional<double> settling_time_s;
  double peak_velocity_rad_s = 0, peak_current_a = 0, peak_iq_a = 0;  // |·| maxima
  double peak_mech_power_w = 0, peak_loss_power_w = 0, peak_input_power_w = 0;
  MotorEnergy energy;
  int stick_events = 0, breakaway_events = 0;
  bool stuck_at_end = false;
  double total_inertia_kg_m2 = 0;
  LinearStability stability;
  long steps = 0, rejected_steps = 0, rhs_evaluations = 0;
};

// A located friction event (Eq 5.21): the rotor stops and sticks, breaks away from rest, or
// stops with |Te − Tl| ≥ Bs,max and reverses at once.
struct FrictionEvent {
  enum class Kind { kStick, kBreakaway, kReversal };
  double t_s = 0;
  Kind kind = Kind::kStick;
  double position_rad = 0;
  double net_torque_nm = 0;  // Te − Tl at the event
};
inline constexpr size_t kMaxLoggedFrictionEvents = 1000;

struct MotorRunResult {
  Verdict verdict;                  // converged = the run reached duration_s without diverging
  std::vector<MotorSample> series;  // t = 0, output_dt, …, duration
  MotorRunSummary summary;
  std::vector<LimitCheck> limits;
  std::vector<FrictionEvent> friction_events;  // the first kMaxLoggedFrictionEvents
  std::vector<std::string> warnings;
  std::string summary_text;
};

// Validates the spec (returned errors are the spec's FieldErrors; nothing is run then), runs it.
// Throws Cancelled if `progress` returns false.
MotorRunResult RunMotor(const MotorRunSpec& spec, const ProgressCallback& progress = {},
                        FieldErrors* errors = nullptr);

}  // namespace cablessail::engine::motor
