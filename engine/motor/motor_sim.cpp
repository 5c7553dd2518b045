#include "engine/motor/motor_sim.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "engine/common/roots.hpp"

namespace cablessail::engine::motor {

std::optional<MotorMode> ParseMotorMode(std::string_view name) {
  if (name == "voltage") return MotorMode::kVoltage;
  if (name == "torque") return MotorMode::kTorque;
  if (name == "position") return MotorMode::kPosition;
  return std::nullopt;
}

std::string_view MotorModeName(MotorMode mode) {
  switch (mode) {
    case MotorMode::kVoltage:
      return "voltage";
    case MotorMode::kTorque:
      return "torque";
    case MotorMode::kPosition:
      return "position";
  }
  return "unknown";
}

namespace {

bool Finite(double v) { return std::isfinite(v); }

void Positive(FieldErrors& e, const char* path, double v) {
  if (!Finite(v) || !(v > 0.0)) e.push_back({path, "must be > 0"});
}

bool AllFinite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

double Horner(const std::vector<double>& c, double x) {
  double acc = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + *it;
  return acc;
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
  const double tl = torque_fn_nm ? torque_fn_nm(x) : Horner(torque_poly_nm, x);
  if (!std::isfinite(tl)) return tl;  // passes through: the run reports a non-finite load
  return cable && (x <= 0.0 || tl < 0.0) ? 0.0 : tl;  // a slack cable pulls nothing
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

}  // namespace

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

namespace {

// State layout: mechanical, electrical, controller, then energy quadratures (not error-controlled).
enum Idx : int {
  kTheta = 0,
  kOmega,
  kId,
  kIq,
  kXd,  // current-d PI integral [V]
  kXq,  // current-q PI integral [V]
  kXw,  // velocity PI integral [A]
  kPf,  // filtered position set point [rad]
  kVf,  // its rate [rad/s]
  kEin,
  kEloss,
  kEmech,
  kEfric,
  kEload,
  kN
};
constexpr int kNControlled = kEin;
using State = std::array<double, kN>;

// Friction phase: stuck (θ frozen, ω = 0) or slipping in direction dir = ±1.
struct Phase {
  bool stuck = false;
  int dir = 1;
};

struct Commands {
  double vd = 0, vq = 0, dxd = 0, dxq = 0, dxw = 0, dpf = 0, dvf = 0;
};

struct Point {  // algebraic outputs at a state
  double vd, vq, id, iq, omega, te, tl, bf, pin, ploss, pmech;
};

class Model {
 public:
  explicit Model(const MotorRunSpec& s) : spec_(s), ctl_(s.controller) {
    const MotorParams& m = s.motor;
    r_ = m.resistance_ohm;
    ld_ = m.inductance_d_h;
    lq_ = m.inductance_q_h;
    p_ = static_cast<double>(m.pole_pairs);
    lambda_ = m.FluxLinkageWb();
    kt_ = m.torque_constant_nm_per_a;
    ke_ = m.BackEmfConstantVSPerRad();
    j_ = m.rotor_inertia_kg_m2 + s.winch.InertiaKgM2();
    bv_ = m.friction.viscous_nm_s;
    bc_ = m.friction.coulomb_nm;
    bs_ = m.friction.static_max_nm;
    vlim_ = ctl_.voltage_limit_v ? *ctl_.voltage_limit_v : m.MaxPhaseVoltageV();
    ilim_ = ctl_.current_limit_a;
    ideal_ = s.ideal_motor;
    discrete_ = ctl_.timing == ControlTiming::kOdriveDiscrete && s.mode != MotorMode::kVoltage;
    filter_ = s.mode == MotorMode::kPosition && ctl_.input_filter_enabled;
    eta_ = s.load.cable_stretch_ratio;
  }

  double inertia() const { return j_; }
  bool ideal() const { return ideal_; }
  bool discrete() const { return discrete_; }
  double static_friction() const { return bs_; }
  long evaluations() const { return evals_; }

  double LoadTorque(double theta) const { return spec_.load.TorqueNm(eta_ * theta); }
  double ElectricTorque(double id, double iq) const {
    return 1.5 * p_ * (lambda_ * iq + (ld_ - lq_) * id * iq);
  }
  double NetTorque(const State& y) const {
    return ElectricTorque(y[kId], y[kIq]) - LoadTorque(y[kTheta]);
  }
  double MagneticEnergy(const State& y) const {
    return 0.75 * (ld_ * y[kId] * y[kId] + lq_ * y[kIq] * y[kIq]);
  }

  void ClampVoltage(double& vd, double& vq, bool* saturated) const {
    const double mag = std::hypot(vd, vq);
    *saturated = mag > vlim_;
    if (*saturated) {
      vd *= vlim_ / mag;
      vq *= vlim_ / mag;
    }
  }
  double ClampCurrent(double i) const { return std::clamp(i, -ilim_, ilim_); }
  double ClampVelocity(double w) const {
    if (!ctl_.velocity_limit_rad_s) return w;
    return std::clamp(w, -*ctl_.velocity_limit_rad_s, *ctl_.velocity_limit_rad_s);
  }

  // Back-calculation tracking gain Ki/Kp [1/s] (the PI zero); 0 if Kp = 0.
  static double BackCalculation(double kp, double ki) { return kp > 0.0 ? ki / kp : 0.0; }

  // Continuous-time controller (Eq 5.32–5.33, 5.40, 5.41, 5.47): commands and integrator rates.
  // Anti-windup by back-calculation: when an output saturates, its integrator is pulled back at
  // Ki/Kp times the clipped amount. This keeps the right-hand side continuous (an on/off
  // conditional integrator slides along the limit and makes an adaptive solver chatter).
  Commands ContinuousCommands(const State& y) const {
    Commands u;
    if (spec_.mode == MotorMode::kVoltage) {
      u.vd = spec_.setpoint.voltage_d_v;
      u.vq = spec_.setpoint.voltage_q_v;
      bool sat = false;
      if (!ideal_) ClampVoltage(u.vd, u.vq, &sat);
      return u;
    }
    double iq_ref = 0.0;
    if (spec_.mode == MotorMode::kTorque) {
      iq_ref = ClampCurrent(spec_.setpoint.current_a);
    } else {
      double pr = spec_.setpoint.position_rad;
      if (filter_) {
        pr = y[kPf];
        u.dpf = y[kVf];
        u.dvf = ctl_.input_filter.ki * (spec_.setpoint.position_rad - y[kPf]) -
                ctl_.input_filter.kp * y[kVf];
      }
      const double wr = ClampVelocity(ctl_.position_kp_per_s * (pr - y[kTheta]));
      const double werr = wr - y[kOmega];
      const double iq_unsat = ctl_.velocity_kp_a_per_rad_s * werr + y[kXw];
      iq_ref = ClampCurrent(iq_unsat);
      u.dxw = ctl_.velocity_ki_a_per_rad * werr +
              BackCalculation(ctl_.velocity_kp_a_per_rad_s, ctl_.velocity_ki_a_per_rad) *
                  (iq_ref - iq_unsat);
    }
    const double ed = 0.0 - y[kId];
    const double eq = iq_ref - y[kIq];
    u.vd = ctl_.current_d.kp * ed + y[kXd];
    u.vq = ctl_.current_q.kp * eq + y[kXq];
    const double vd_unsat = u.vd, vq_unsat = u.vq;
    bool sat = false;
    ClampVoltage(u.vd, u.vq, &sat);
    u.dxd = ctl_.current_d.ki * ed +
            BackCalculation(ctl_.current_d.kp, ctl_.current_d.ki) * (u.vd - vd_unsat);
    u.dxq = ctl_.current_q.ki * eq +
            BackCalculation(ctl_.current_q.kp, ctl_.current_q.ki) * (u.vq - vq_unsat);
    return u;
  }

  // ODrive discrete loop tick (Eq 5.23–5.27, Kd_i = Ki·Ts): updates the controller states in `y`
  // and the voltages held until the next tick. The filter uses semi-implicit Euler.
  void Tick(State& y) {
    const double ts = ctl_.sample_time_s;
    double iq_ref = 0.0;
    if (spec_.mode == MotorMode::kTorque) {
      iq_ref = ClampCurrent(spec_.setpoint.current_a);
    } else {
      double pr = spec_.setpoint.position_rad;
      if (filter_) {
        const double accel = ctl_.input_filter.ki * (spec_.setpoint.position_rad - y[kPf]) -
                             ctl_.input_filter.kp * y[kVf];
        y[kVf] += ts * accel;
        y[kPf] += ts * y[kVf];
        pr = y[kPf];
      }
      const double wr = ClampVelocity(ctl_.position_kp_per_s * (pr - y[kTheta]));
      const double werr = wr - y[kOmega];
      const double xw = y[kXw] + DiscreteIntegralGain(ctl_.velocity_ki_a_per_rad, ts) * werr;
      const double iq_unsat = ctl_.velocity_kp_a_per_rad_s * werr + xw;
      iq_ref = ClampCurrent(iq_unsat);
      if (!(iq_ref != iq_unsat && werr * iq_unsat > 0.0)) y[kXw] = xw;
    }
    const double ed = -y[kId];
    const double eq = iq_ref - y[kIq];
    const double xd = y[kXd] + DiscreteIntegralGain(ctl_.current_d.ki, ts) * ed;
    const double xq = y[kXq] + DiscreteIntegralGain(ctl_.current_q.ki, ts) * eq;
    double vd = ctl_.current_d.kp * ed + xd;
    double vq = ctl_.current_q.kp * eq + xq;
    bool sat = false;
    ClampVoltage(vd, vq, &sat);
    if (!(sat && ed * vd > 0.0)) y[kXd] = xd;
    if (!(sat && eq * vq > 0.0)) y[kXq] = xq;
    vd_hold_ = vd;
    vq_hold_ = vq;
  }

  Point Evaluate(const State& y, Phase ph, Commands* u_out) const {
    Point pt{};
    if (ideal_) {
      pt.vd = spec_.setpoint.voltage_d_v;
      pt.vq = spec_.setpoint.voltage_q_v;
      pt.tl = LoadTorque(y[kTheta]);
      pt.iq = pt.tl / kt_;
      pt.id = pt.vd / r_;
      pt.omega = (pt.vq - r_ * pt.iq) / ke_;
      pt.te = pt.tl;  // J = 0, no friction: Te = Tl (Eq 5.44)
      pt.bf = 0.0;
    } else {
      Commands u;
      if (discrete_) {
        u.vd = vd_hold_;
        u.vq = vq_hold_;
      } else {
        u = ContinuousCommands(y);
      }
      if (u_out) *u_out = u;
      pt.vd = u.vd;
      pt.vq = u.vq;
      pt.id = y[kId];
      pt.iq = y[kIq];
      pt.omega = ph.stuck ? 0.0 : y[kOmega];
      pt.te = ElectricTorque(pt.id, pt.iq);
      pt.tl = LoadTorque(y[kTheta]);
      pt.bf = ph.stuck ? pt.te - pt.tl : bv_ * pt.omega + bc_ * ph.dir;
    }
    pt.pin = 1.5 * (pt.vd * pt.id + pt.vq * pt.iq);
    pt.ploss = 1.5 * r_ * (pt.id * pt.id + pt.iq * pt.iq);
    pt.pmech = pt.te * pt.omega;
    return pt;
  }

  void Rhs(const State& y, Phase ph, State& dy) const {
    ++evals_;
    Commands u;
    const Point pt = Evaluate(y, ph, &u);
    dy.fill(0.0);
    if (ideal_) {
      dy[kTheta] = pt.omega;
    } else {
      const double we = p_ * y[kOmega];
      dy[kId] = (pt.vd - r_ * y[kId] + we * lq_ * y[kIq]) / ld_;
      dy[kIq] = (pt.vq - r_ * y[kIq] - we * ld_ * y[kId] - we * lambda_) / lq_;
      if (!ph.stuck) {
        dy[kTheta] = y[kOmega];
        dy[kOmega] = (pt.te - pt.tl - pt.bf) / j_;
      }
      if (!discrete_) {
        dy[kXd] = u.dxd;
        dy[kXq] = u.dxq;
        dy[kXw] = u.dxw;
        dy[kPf] = u.dpf;
        dy[kVf] = u.dvf;
      }
    }
    dy[kEin] = pt.pin;
    dy[kEloss] = pt.ploss;
    dy[kEmech] = pt.pmech;
    dy[kEfric] = pt.bf * pt.omega;
    dy[kEload] = pt.tl * pt.omega;
  }

 private:
  const MotorRunSpec& spec_;
  const ControllerParams& ctl_;
  double r_ = 0, ld_ = 0, lq_ = 0, p_ = 0, lambda_ = 0, kt_ = 0, ke_ = 0, j_ = 0;
  double bv_ = 0, bc_ = 0, bs_ = 0, vlim_ = 0, ilim_ = 0, eta_ = 1;
  bool ideal_ = false, discrete_ = false, filter_ = false;
  double vd_hold_ = 0, vq_hold_ = 0;
  mutable long evals_ = 0;
};

// Dormand–Prince 5(4) tableau.
constexpr double kA21 = 1.0 / 5.0;
constexpr double kA31 = 3.0 / 40.0, kA32 = 9.0 / 40.0;
constexpr double kA41 = 44.0 / 45.0, kA42 = -56.0 / 15.0, kA43 = 32.0 / 9.0;
constexpr double kA51 = 19372.0 / 6561.0, kA52 = -25360.0 / 2187.0, kA53 = 64448.0 / 6561.0,
                 kA54 = -212.0 / 729.0;
constexpr double kA61 = 9017.0 / 3168.0, kA62 = -355.0 / 33.0, kA63 = 46732.0 / 5247.0,
                 kA64 = 49.0 / 176.0, kA65 = -5103.0 / 18656.0;
constexpr double kB1 = 35.0 / 384.0, kB3 = 500.0 / 1113.0, kB4 = 125.0 / 192.0,
                 kB5 = -2187.0 / 6784.0, kB6 = 11.0 / 84.0;
constexpr double kE1 = 71.0 / 57600.0, kE3 = -71.0 / 16695.0, kE4 = 71.0 / 1920.0,
                 kE5 = -17253.0 / 339200.0, kE6 = 22.0 / 525.0, kE7 = -1.0 / 40.0;

class Stepper {
 public:
  Stepper(const Model& model, double rtol, double atol) : model_(model), rtol_(rtol), atol_(atol) {}

  // One step of size h from (y0, k1 = f(y0)); writes y1 and k7 = f(y1); returns the scaled error
  // norm (max over the controlled states).
  double Step(const State& y0, const State& k1, double h, Phase ph, State& y1, State& k7) {
    State tmp;
    for (int i = 0; i < kN; ++i) tmp[i] = y0[i] + h * kA21 * k1[i];
    model_.Rhs(tmp, ph, k2_);
    for (int i = 0; i < kN; ++i) tmp[i] = y0[i] + h * (kA31 * k1[i] + kA32 * k2_[i]);
    model_.Rhs(tmp, ph, k3_);
    for (int i = 0; i < kN; ++i)
      tmp[i] = y0[i] + h * (kA41 * k1[i] + kA42 * k2_[i] + kA43 * k3_[i]);
    model_.Rhs(tmp, ph, k4_);
    for (int i = 0; i < kN; ++i) {
      tmp[i] = y0[i] + h * (kA51 * k1[i] + kA52 * k2_[i] + kA53 * k3_[i] + kA54 * k4_[i]);
    }
    model_.Rhs(tmp, ph, k5_);
    for (int i = 0; i < kN; ++i) {
      tmp[i] = y0[i] +
               h * (kA61 * k1[i] + kA62 * k2_[i] + kA63 * k3_[i] + kA64 * k4_[i] + kA65 * k5_[i]);
    }
    model_.Rhs(tmp, ph, k6_);
    for (int i = 0; i < kN; ++i) {
      y1[i] = y0[i] + h * (kB1 * k1[i] + kB3 * k3_[i] + kB4 * k4_[i] + kB5 * k5_[i] + kB6 * k6_[i]);
    }
    model_.Rhs(y1, ph, k7);
    double err = 0.0;
    for (int i = 0; i < kNControlled; ++i) {
      const double e = h * (kE1 * k1[i] + kE3 * k3_[i] + kE4 * k4_[i] + kE5 * k5_[i] +
                            kE6 * k6_[i] + kE7 * k7[i]);
      const double sc = atol_ + rtol_ * std::max(std::abs(y0[i]), std::abs(y1[i]));
      err = std::max(err, std::abs(e) / sc);
    }
    return err;
  }

 private:
  const Model& model_;
  double rtol_, atol_;
  State k2_{}, k3_{}, k4_{}, k5_{}, k6_{};
};

struct LimitTracker {
  LimitCheck check;
  void Observe(double value, double t, double dt) {
    if (value > check.peak) {
      check.peak = value;
      check.peak_time_s = t;
    }
    if (value > check.limit) {
      if (!check.exceeded) check.first_exceeded_s = t;
      check.exceeded = true;
      check.time_exceeded_s += dt;
    }
  }
};

std::string Format(const char* fmt, double a) {
  char buf[128];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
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

MotorRunResult RunMotor(const MotorRunSpec& spec, const ProgressCallback& progress,
                        FieldErrors* errors) {
  MotorRunResult res;
  {
    FieldErrors e = spec.Validate();
    if (!e.empty()) {
      res.verdict.message = "invalid spec: " + e.front().path + " " + e.front().message;
      if (errors) *errors = std::move(e);
      return res;
    }
  }
  Model model(spec);
  const IntegratorOptions& opt = spec.integrator;
  Stepper stepper(model, opt.relative_tolerance, opt.absolute_tolerance);
  const double t_end = spec.duration_s;
  const double ts = spec.controller.sample_time_s;

  State y{};
  y[kTheta] = spec.initial_position_rad;
  y[kOmega] = model.ideal() ? 0.0 : spec.initial_velocity_rad_s;
  y[kPf] = spec.initial_position_rad;
  Phase ph;
  if (model.discrete()) model.Tick(y);
  if (!model.ideal()) {
    if (y[kOmega] != 0.0) {
      ph.dir = y[kOmega] > 0.0 ? 1 : -1;
    } else {
      const double tnet = model.NetTorque(y);
      ph.stuck = std::abs(tnet) < model.static_friction();
      ph.dir = tnet >= 0.0 ? 1 : -1;
    }
  }
  const State y_start = y;
  {
    State f0;
    model.Rhs(y, ph, f0);
    bool finite = true;
    for (double v : f0) finite = finite && std::isfinite(v);
    if (!finite || !std::isfinite(model.LoadTorque(y[kTheta]))) {
      res.verdict.message = "the model is not finite at the initial state (check the load)";
      res.summary_text =
          std::string(MotorModeName(spec.mode)) + " mode: FAILED: " + res.verdict.message;
      return res;
    }
  }

  LimitTracker lim_current{{"safe_current", "A", spec.limits.safe_current_a}};
  LimitTracker lim_regen_cont{{"regen_continuous", "W", spec.limits.regen_continuous_w}};
  LimitTracker lim_regen_peak{{"regen_peak", "W", spec.limits.regen_peak_w}};
  LimitTracker lim_supply{{"supply_power", "W", spec.limits.supply_power_w}};
  MotorRunSummary& sum = res.summary;
  sum.total_inertia_kg_m2 = model.inertia();
  // Settling: position mode is tracked at every accepted step against the set point; the other
  // modes settle toward their final position, known only at the end (output samples are used).
  const bool track_band = spec.mode == MotorMode::kPosition;
  const double band = std::max(spec.settling_band_fraction *
                                   std::abs(spec.setpoint.position_rad - spec.initial_position_rad),
                               1e-9);
  double last_outside_s = -1.0, first_inside_s = 0.0;
  bool inside_after_outside = true;

  const double radius = spec.winch.radius_m;
  auto make_sample = [&](double t, const State& s) {
    const Point pt = model.Evaluate(s, ph, nullptr);
    MotorSample m;
    m.t_s = t;
    m.position_rad = s[kTheta];
    m.velocity_rad_s = pt.omega;
    m.id_a = pt.id;
    m.iq_a = pt.iq;
    m.vd_v = pt.vd;
    m.vq_v = pt.vq;
    m.torque_nm = pt.te;
    m.load_torque_nm = pt.tl;
    m.friction_torque_nm = pt.bf;
    m.cable_tension_n = pt.tl / radius;
    m.mech_power_w = pt.pmech;
    m.loss_power_w = pt.ploss;
    m.input_power_w = pt.pin;
    if (!spec.load.tip_deflection_poly_m.empty()) {
      m.tip_deflection_m = Horner(spec.load.tip_deflection_poly_m, pt.tl);
    }
    m.stuck = ph.stuck;
    return m;
  };
  auto observe = [&](double t, const State& s, double dt) {
    const Point pt = model.Evaluate(s, ph, nullptr);
    const double imag = std::hypot(pt.id, pt.iq);
    sum.peak_velocity_rad_s = std::max(sum.peak_velocity_rad_s, std::abs(pt.omega));
    sum.peak_current_a = std::max(sum.peak_current_a, imag);
    sum.peak_iq_a = std::max(sum.peak_iq_a, std::abs(pt.iq));
    sum.peak_mech_power_w = std::max(sum.peak_mech_power_w, std::abs(pt.pmech));
    sum.peak_loss_power_w = std::max(sum.peak_loss_power_w, pt.ploss);
    sum.peak_input_power_w = std::max(sum.peak_input_power_w, pt.pin);
    lim_current.Observe(imag, t, dt);
    lim_regen_cont.Observe(std::max(0.0, -pt.pin), t, dt);
    lim_regen_peak.Observe(std::max(0.0, -pt.pin), t, dt);
    lim_supply.Observe(pt.pin, t, dt);
    if (track_band && std::abs(s[kTheta] - spec.setpoint.position_rad) > band) {
      last_outside_s = t;
      inside_after_outside = false;
    } else if (track_band && !inside_after_outside) {
      first_inside_s = t;
      inside_after_outside = true;
    }
  };

  const long n_out = static_cast<long>(std::llround(std::ceil(t_end / spec.output_dt_s - 1e-9)));
  res.series.reserve(static_cast<size_t>(n_out) + 1);
  res.series.push_back(make_sample(0.0, y));
  observe(0.0, y, 0.0);

  long out_k = 1;
  auto out_time = [&](long k) {
    return std::min(t_end, static_cast<double>(k) * spec.output_dt_s);
  };
  long tick_k = 1;
  auto tick_time = [&](long k) { return static_cast<double>(k) * ts; };

  State k1, y1, k7;
  model.Rhs(y, ph, k1);
  double t = 0.0;
  double h = std::min(opt.initial_step_s, opt.max_step_s);
  double err_prev = 1e-4;
  const long max_events = 1'000'000;
  bool failed = false;

  // False position (Illinois, engine/common/roots.hpp) on the step size for g crossing zero inside
  // (0, h_full].
  auto locate = [&](const State& y0, const State& k1_0, double h_full, double g0, double g1,
                    auto g_of) {
    State ym = y1, km;
    const auto root = FindRootIllinois(
        [&](double hm) {
          stepper.Step(y0, k1_0, hm, ph, ym, km);
          return g_of(ym);
        },
        0.0, h_full, g0, g1, 80,
        [&](double, double gm, double a, double b) {
          return std::abs(gm) <= 1e-13 || (b - a) <= 1e-15 * std::max(1.0, t);
        });
    return std::make_pair(root.evaluations > 0 ? root.x : h_full, ym);
  };

  double last_reported = -1.0;
  auto report = [&](double fraction) {
    if (!progress || !(fraction > last_reported)) return;
    last_reported = fraction;
    if (!progress(fraction)) throw Cancelled{};
  };
  auto log_event = [&](double t_ev, FrictionEvent::Kind kind, double theta, double tnet) {
    if (res.friction_events.size() < kMaxLoggedFrictionEvents) {
      res.friction_events.push_back({t_ev, kind, theta, tnet});
    }
  };
  auto hermite = [](double a, double b, double fa, double fb, double h_step, double u) {
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * a + (u3 - 2 * u2 + u) * h_step * fa + (-2 * u3 + 3 * u2) * b +
           (u3 - u2) * h_step * fb;
  };
  auto hidden_crossing = [&](const State& a, const State& fa, const State& b, const State& fb,
                             double h_step) {
    const double bs = model.static_friction();
    for (int k = 1; k < 8; ++k) {
      const double u = k / 8.0;
      if (!ph.stuck) {
        if (ph.dir * a[kOmega] > 0.0 && ph.dir * b[kOmega] > 0.0 &&
            ph.dir * hermite(a[kOmega], b[kOmega], fa[kOmega], fb[kOmega], h_step, u) < 0.0) {
          return true;
        }
      } else {
        State m = a;
        m[kId] = hermite(a[kId], b[kId], fa[kId], fb[kId], h_step, u);
        m[kIq] = hermite(a[kIq], b[kIq], fa[kIq], fb[kIq], h_step, u);
        if (bs - std::abs(model.NetTorque(b)) > 0.0 && bs - std::abs(model.NetTorque(m)) < 0.0) {
          return true;
        }
      }
    }
    return false;
  };

  while (t < t_end) {
    double t_stop = out_time(out_k);
    if (model.discrete()) t_stop = std::min(t_stop, tick_time(tick_k));
    const double remaining = t_stop - t;
    const bool capped = h >= remaining;
    const double hs = capped ? remaining : h;
    if (hs <= 1e-14 * std::max(1.0, t) && !capped) {
      res.verdict.message = Format("step size underflow at t = %.6g s", t);
      failed = true;
      break;
    }
    const double err = stepper.Step(y, k1, hs, ph, y1, k7);
    if (!(err <= 1.0)) {
      ++sum.rejected_steps;
      const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
      h = hs * fac;
      continue;
    }
    ++sum.steps;
    if ((sum.steps & 4095) == 0) report(t / t_end);
    if (sum.steps > opt.max_steps) {
      res.verdict.message = Format("step budget exhausted at t = %.6g s", t);
      failed = true;
      break;
    }
    // Step size for the next step (PI controller, Gustafsson / Hairer DOPRI5 constants).
    {
      const double e = std::max(err, 1e-10);
      double fac = 0.9 * std::pow(e, -0.17) * std::pow(err_prev, 0.04);
      fac = std::clamp(fac, 0.2, 5.0);
      err_prev = e;
      // A step shortened to land on an output time or tick says nothing about the step size
      // the solution allows: do not let it shrink the next one.
      h = std::min(opt.max_step_s, capped ? std::max(h, hs * fac) : hs * fac);
    }

    {
      bool finite = true;
      for (double v : y1) finite = finite && std::isfinite(v);
      if (!finite || std::abs(y1[kOmega]) > 1e6 || std::abs(y1[kIq]) > 1e6 ||
          std::abs(y1[kTheta]) > 1e9) {
        res.verdict.message = Format("the simulation diverged at t = %.6g s", t + hs);
        failed = true;
        break;
      }
    }

    // A sign change of the event function inside the step that the end points do not show
    // (ω dipping through zero and back, or a torque spike through ±Bs,max): look at the cubic
    // Hermite interpolant of the step and retry shorter if it crosses.
    if (!model.ideal() && hidden_crossing(y, k1, y1, k7, hs)) {
      h = 0.25 * hs;
      --sum.steps;
      continue;
    }

    // Friction events.
    bool event = false;
    if (!model.ideal() && sum.stick_events + sum.breakaway_events < max_events) {
      if (!ph.stuck) {
        const double g0 = ph.dir * y[kOmega];
        const double g1 = ph.dir * y1[kOmega];
        if (g1 < 0.0 && g0 <= 0.0) {
          // Left rest and came back within one step (only right after a breakaway): retry shorter.
          h = 0.25 * hs;
          --sum.steps;
          continue;
        }
        if (g1 < 0.0 && g0 > 0.0) {
          auto [he, ye] =
              locate(y, k1, hs, g0, g1, [&](const State& s) { return ph.dir * s[kOmega]; });
          const double t_ev = t + he;
          ye[kOmega] = 0.0;
          const double tnet = model.NetTorque(ye);
          if (std::abs(tnet) < model.static_friction()) {
            ph.stuck = true;
            ++sum.stick_events;
            log_event(t_ev, FrictionEvent::Kind::kStick, ye[kTheta], tnet);
          } else {
            ph.dir = tnet > 0.0 ? 1 : -1;
            ++sum.breakaway_events;
            log_event(t_ev, FrictionEvent::Kind::kReversal, ye[kTheta], tnet);
          }
          observe(t_ev, ye, he);
          t = t_ev;
          y = ye;
          event = true;
        }
      } else {
        const double bs = model.static_friction();
        const double g1 = bs - std::abs(model.NetTorque(y1));
        if (g1 <= 0.0) {
          const double g0 = bs - std::abs(model.NetTorque(y));
          auto [he, ye] = locate(y, k1, hs, g0, g1,
                                 [&](const State& s) { return bs - std::abs(model.NetTorque(s)); });
          const double tnet = model.NetTorque(ye);
          ph.stuck = false;
          ph.dir = tnet > 0.0 ? 1 : -1;
          ++sum.breakaway_events;
          log_event(t + he, FrictionEvent::Kind::kBreakaway, ye[kTheta], tnet);
          observe(t + he, ye, he);
          t += he;
          y = ye;
          event = true;
        }
      }
    }
    if (event) {
      model.Rhs(y, ph, k1);
      continue;
    }

    t = capped ? t_stop : t + hs;
    y = y1;
    k1 = k7;
    observe(t, y, hs);
    if (capped) {
      if (model.discrete() && t == tick_time(tick_k)) {
        model.Tick(y);
        ++tick_k;
        model.Rhs(y, ph, k1);
      }
      if (t == out_time(out_k)) {
        res.series.push_back(make_sample(t, y));
        ++out_k;
        report(t / t_end);
      }
    }
  }

  // Summary.
  const MotorSample last = make_sample(t, y);
  sum.final_position_rad = last.position_rad;
  sum.final_velocity_rad_s = last.velocity_rad_s;
  sum.final_id_a = last.id_a;
  sum.final_iq_a = last.iq_a;
  sum.final_load_torque_nm = last.load_torque_nm;
  sum.final_torque_nm = last.torque_nm;
  sum.stuck_at_end = ph.stuck;
  const bool position_mode = spec.mode == MotorMode::kPosition;
  sum.target_position_rad = position_mode ? spec.setpoint.position_rad : last.position_rad;
  sum.final_position_error_rad =
      position_mode ? spec.setpoint.position_rad - last.position_rad : 0.0;
  if (track_band) {
    if (inside_after_outside) {
      sum.settling_time_s = last_outside_s < 0.0 ? 0.0 : first_inside_s;
    }
  } else {
    const double band_final = std::max(
        spec.settling_band_fraction * std::abs(sum.target_position_rad - spec.initial_position_rad),
        1e-9);
    std::optional<double> settle = 0.0;
    for (size_t i = 0; i < res.series.size(); ++i) {
      if (std::abs(res.series[i].position_rad - sum.target_position_rad) > band_final) {
        settle =
            i + 1 < res.series.size() ? std::optional<double>(res.series[i + 1].t_s) : std::nullopt;
      }
    }
    sum.settling_time_s = settle;
  }
  {
    MotorEnergy& e = sum.energy;
    e.input_j = y[kEin];
    e.copper_loss_j = y[kEloss];
    e.mechanical_j = y[kEmech];
    e.friction_j = y[kEfric];
    e.load_work_j = y[kEload];
    if (!model.ideal()) {
      e.magnetic_change_j = model.MagneticEnergy(y) - model.MagneticEnergy(y_start);
      const double w1 = ph.stuck ? 0.0 : y[kOmega];
      e.kinetic_change_j = 0.5 * model.inertia() * (w1 * w1 - y_start[kOmega] * y_start[kOmega]);
    }
    e.balance_residual_j = e.input_j - (e.copper_loss_j + e.magnetic_change_j + e.friction_j +
                                        e.load_work_j + e.kinetic_change_j);
    const double scale = std::max({std::abs(e.input_j), std::abs(e.copper_loss_j),
                                   std::abs(e.mechanical_j), std::abs(e.load_work_j), 1e-300});
    e.balance_relative = std::abs(e.balance_residual_j) / scale;
  }
  sum.rhs_evaluations = model.evaluations();

  // Linear stability about the target equilibrium (position mode) or the final state.
  {
    State ye = y;
    std::vector<int> idx;
    if (model.ideal()) {
      idx = {kTheta};
    } else {
      idx = {kTheta, kOmega, kId, kIq};
      if (spec.mode != MotorMode::kVoltage) idx.insert(idx.end(), {kXd, kXq});
      if (position_mode) {
        const double iq =
            model.LoadTorque(spec.setpoint.position_rad) / spec.motor.torque_constant_nm_per_a;
        ye = State{};
        ye[kTheta] = spec.setpoint.position_rad;
        ye[kIq] = iq;
        ye[kXq] = spec.motor.resistance_ohm * iq;
        ye[kXw] = iq;
        ye[kPf] = spec.setpoint.position_rad;
        idx.push_back(kXw);
        if (spec.controller.input_filter_enabled) idx.insert(idx.end(), {kPf, kVf});
      } else {
        ye[kOmega] = 0.0;
      }
    }
    // Linearise with the continuous controller even when the run used the discrete loop.
    MotorRunSpec cont = spec;
    cont.controller.timing = ControlTiming::kContinuous;
    Model lin(cont);
    sum.stability = Linearise(lin, ye, idx);
    if (model.discrete()) sum.stability.note += " (discrete sampling not included)";
  }

  res.limits = {lim_current.check, lim_regen_cont.check, lim_regen_peak.check, lim_supply.check};
  for (LimitCheck& c : res.limits) c.excess = c.exceeded ? c.peak - c.limit : 0.0;

  if (!failed) {
    res.verdict.converged = true;
    res.verdict.message = "reached the end of the run";
  }
  res.verdict.iterations =
      static_cast<int>(std::min<long>(sum.steps, std::numeric_limits<int>::max()));
  res.verdict.residual = sum.energy.balance_relative;
  if (spec.mode == MotorMode::kTorque &&
      std::abs(spec.setpoint.current_a) > spec.controller.current_limit_a) {
    res.warnings.push_back("the current set point is above the current limit and was clamped to " +
                           Format("%.6g A", spec.controller.current_limit_a));
  }
  if (spec.mode == MotorMode::kVoltage && !spec.ideal_motor) {
    const double vlim = spec.controller.voltage_limit_v ? *spec.controller.voltage_limit_v
                                                        : spec.motor.MaxPhaseVoltageV();
    if (std::hypot(spec.setpoint.voltage_d_v, spec.setpoint.voltage_q_v) > vlim) {
      res.warnings.push_back("the voltage set point is above the voltage limit and was scaled to " +
                             Format("%.6g V", vlim));
    }
  }
  AppendLoadRangeWarnings(spec.load, res.series, res.warnings);
  if (sum.stick_events + sum.breakaway_events >= max_events) {
    res.warnings.push_back(
        "friction event budget exhausted; friction handled without events after that");
  }
  if (sum.stability.computed && !sum.stability.stable) {
    res.warnings.push_back(
        Format("the linearised closed loop is not stable (largest pole real part %.4g 1/s)",
               sum.stability.max_real_part_per_s));
  }
  if (!spec.winch.InertiaFromGeometry() && spec.winch.InertiaKgM2() > 1e-3) {
    res.warnings.push_back(
        "the winch inertia was set to " + Format("%.6g", spec.winch.InertiaKgM2()) +
        " kg m^2, far above what a 12.91 g, 0.25 in winch can have (the thesis' printed 0.66164 "
        "reads as kg mm^2)");
  }

  // Human summary.
  std::string s = std::string(MotorModeName(spec.mode)) + " mode";
  if (model.ideal()) s += " (ideal motor)";
  if (model.discrete()) s += ", ODrive discrete loop";
  s += Format(", %.6g s", t) + ": final position " + Format("%.6g rad", sum.final_position_rad);
  if (position_mode) s += Format(" (error %.3g rad)", sum.final_position_error_rad);
  s += sum.settling_time_s ? Format(", settled at %.4g s", *sum.settling_time_s) : ", not settled";
  s += Format("; peak current %.4g A", sum.peak_current_a) +
       Format(", final iq %.4g A", sum.final_iq_a) +
       Format("; peak mechanical power %.4g W", sum.peak_mech_power_w) +
       Format(", peak copper loss %.4g W", sum.peak_loss_power_w);
  for (const LimitCheck& c : res.limits) {
    if (c.exceeded) {
      s += "; exceeds " + c.name + " " + Format("%.4g ", c.limit) + c.unit + " from " +
           Format("%.4g s", c.first_exceeded_s) + " by " + Format("%.4g ", c.excess) + c.unit;
    }
  }
  if (!res.verdict.converged) s += "; FAILED: " + res.verdict.message;
  for (const std::string& w : res.warnings) s += "; warning: " + w;
  res.summary_text = s;
  return res;
}

}  // namespace cablessail::engine::motor
