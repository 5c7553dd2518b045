#include "engine/motor/motor_sim.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "engine/common/dormand_prince.hpp"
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

// The motor model's Dormand–Prince 5(4) step (engine/common/dormand_prince.hpp) in a fixed
// friction phase; the energy quadratures are integrated but not error-controlled.
class Stepper {
 public:
  Stepper(const Model& model, double rtol, double atol)
      : model_(model), dp_(rtol, atol, kNControlled) {}

  // One step of size h from (y0, k1 = f(y0)); writes y1 and k7 = f(y1); returns the scaled error
  // norm (max over the controlled states).
  double Step(const State& y0, const State& k1, double h, Phase ph, State& y1, State& k7) {
    return dp_.Step([&](const State& y, State& dy) { model_.Rhs(y, ph, dy); }, y0, k1, h, y1, k7);
  }

 private:
  const Model& model_;
  DormandPrince54<kN> dp_;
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

namespace {

constexpr long kMaxFrictionEvents = 1'000'000;  // then friction is handled without events

// One motor run: the integration state and what is observed along it. Integrate() alternates
// DOPRI5 steps (Stepper), step control (Reject / NextStepSize), the friction-event locator
// (FrictionEvents / Locate) and the observer (Observe, output samples); Finish() writes the
// summary, stability, limits, warnings and text.
class MotorRun {
 public:
  MotorRun(const MotorRunSpec& spec, const ProgressCallback& progress)
      : spec_(spec),
        progress_(progress),
        model_(spec),
        opt_(spec.integrator),
        stepper_(model_, opt_.relative_tolerance, opt_.absolute_tolerance),
        t_end_(spec.duration_s),
        ts_(spec.controller.sample_time_s),
        track_band_(spec.mode == MotorMode::kPosition),
        band_(std::max(spec.settling_band_fraction *
                           std::abs(spec.setpoint.position_rad - spec.initial_position_rad),
                       1e-9)) {}

  MotorRunResult Run() {
    if (!Start()) return std::move(res_);
    Integrate();
    Finish();
    return std::move(res_);
  }

 private:
  enum class EventOutcome { kNone, kRetry, kEvent };

  // Initial state and friction phase; false (with the verdict) if the model is not finite there.
  bool Start() {
    y_[kTheta] = spec_.initial_position_rad;
    y_[kOmega] = model_.ideal() ? 0.0 : spec_.initial_velocity_rad_s;
    y_[kPf] = spec_.initial_position_rad;
    if (model_.discrete()) model_.Tick(y_);
    if (!model_.ideal()) {
      if (y_[kOmega] != 0.0) {
        ph_.dir = y_[kOmega] > 0.0 ? 1 : -1;
      } else {
        const double tnet = model_.NetTorque(y_);
        ph_.stuck = std::abs(tnet) < model_.static_friction();
        ph_.dir = tnet >= 0.0 ? 1 : -1;
      }
    }
    y_start_ = y_;
    State f0;
    model_.Rhs(y_, ph_, f0);
    bool finite = true;
    for (double v : f0) finite = finite && std::isfinite(v);
    if (!finite || !std::isfinite(model_.LoadTorque(y_[kTheta]))) {
      res_.verdict.message = "the model is not finite at the initial state (check the load)";
      res_.summary_text =
          std::string(MotorModeName(spec_.mode)) + " mode: FAILED: " + res_.verdict.message;
      return false;
    }
    sum_.total_inertia_kg_m2 = model_.inertia();
    return true;
  }

  MotorSample MakeSample(double t, const State& s) const {
    const Point pt = model_.Evaluate(s, ph_, nullptr);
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
    m.cable_tension_n = pt.tl / spec_.winch.radius_m;
    m.mech_power_w = pt.pmech;
    m.loss_power_w = pt.ploss;
    m.input_power_w = pt.pin;
    if (!spec_.load.tip_deflection_poly_m.empty()) {
      m.tip_deflection_m = Horner(spec_.load.tip_deflection_poly_m, pt.tl);
    }
    m.stuck = ph_.stuck;
    return m;
  }

  // Peaks, limits and (position mode) the settling band, at every accepted step and event.
  void Observe(double t, const State& s, double dt) {
    const Point pt = model_.Evaluate(s, ph_, nullptr);
    const double imag = std::hypot(pt.id, pt.iq);
    sum_.peak_velocity_rad_s = std::max(sum_.peak_velocity_rad_s, std::abs(pt.omega));
    sum_.peak_current_a = std::max(sum_.peak_current_a, imag);
    sum_.peak_iq_a = std::max(sum_.peak_iq_a, std::abs(pt.iq));
    sum_.peak_mech_power_w = std::max(sum_.peak_mech_power_w, std::abs(pt.pmech));
    sum_.peak_loss_power_w = std::max(sum_.peak_loss_power_w, pt.ploss);
    sum_.peak_input_power_w = std::max(sum_.peak_input_power_w, pt.pin);
    lim_current_.Observe(imag, t, dt);
    lim_regen_cont_.Observe(std::max(0.0, -pt.pin), t, dt);
    lim_regen_peak_.Observe(std::max(0.0, -pt.pin), t, dt);
    lim_supply_.Observe(pt.pin, t, dt);
    if (track_band_ && std::abs(s[kTheta] - spec_.setpoint.position_rad) > band_) {
      last_outside_s_ = t;
      inside_after_outside_ = false;
    } else if (track_band_ && !inside_after_outside_) {
      first_inside_s_ = t;
      inside_after_outside_ = true;
    }
  }

  double OutTime(long k) const {
    return std::min(t_end_, static_cast<double>(k) * spec_.output_dt_s);
  }
  double TickTime(long k) const { return static_cast<double>(k) * ts_; }

  void Report(double fraction) {
    if (!progress_ || !(fraction > last_reported_)) return;
    last_reported_ = fraction;
    if (!progress_(fraction)) throw Cancelled{};
  }

  void Fail(std::string message) {
    res_.verdict.message = std::move(message);
    failed_ = true;
  }

  void Integrate() {
    const long n_out =
        static_cast<long>(std::llround(std::ceil(t_end_ / spec_.output_dt_s - 1e-9)));
    res_.series.reserve(static_cast<size_t>(n_out) + 1);
    res_.series.push_back(MakeSample(0.0, y_));
    Observe(0.0, y_, 0.0);
    model_.Rhs(y_, ph_, k1_);
    h_ = std::min(opt_.initial_step_s, opt_.max_step_s);
    while (t_ < t_end_) {
      double t_stop = OutTime(out_k_);
      if (model_.discrete()) t_stop = std::min(t_stop, TickTime(tick_k_));
      const double remaining = t_stop - t_;
      const bool capped = h_ >= remaining;
      const double hs = capped ? remaining : h_;
      if (hs <= 1e-14 * std::max(1.0, t_) && !capped) {
        Fail(Format("step size underflow at t = %.6g s", t_));
        break;
      }
      const double err = stepper_.Step(y_, k1_, hs, ph_, y1_, k7_);
      if (!(err <= 1.0)) {
        Reject(err, hs);
        continue;
      }
      ++sum_.steps;
      if ((sum_.steps & 4095) == 0) Report(t_ / t_end_);
      if (sum_.steps > opt_.max_steps) {
        Fail(Format("step budget exhausted at t = %.6g s", t_));
        break;
      }
      NextStepSize(err, hs, capped);
      if (Diverged()) {
        Fail(Format("the simulation diverged at t = %.6g s", t_ + hs));
        break;
      }
      // A sign change of the event function inside the step that the end points do not show
      // (ω dipping through zero and back, or a torque spike through ±Bs,max): look at the cubic
      // Hermite interpolant of the step and retry shorter if it crosses.
      const EventOutcome ev =
          !model_.ideal() && HiddenCrossing(hs) ? EventOutcome::kRetry : FrictionEvents(hs);
      if (ev == EventOutcome::kRetry) {
        h_ = 0.25 * hs;
        --sum_.steps;
        continue;
      }
      if (ev == EventOutcome::kEvent) {
        model_.Rhs(y_, ph_, k1_);
        continue;
      }
      Advance(capped, t_stop, hs);
    }
  }

  // Step control: shrink after a rejected step (error norm > 1).
  void Reject(double err, double hs) {
    ++sum_.rejected_steps;
    const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
    h_ = hs * fac;
  }

  // Step size for the next step (PI controller, Gustafsson / Hairer DOPRI5 constants).
  void NextStepSize(double err, double hs, bool capped) {
    const double e = std::max(err, 1e-10);
    double fac = 0.9 * std::pow(e, -0.17) * std::pow(err_prev_, 0.04);
    fac = std::clamp(fac, 0.2, 5.0);
    err_prev_ = e;
    // A step shortened to land on an output time or tick says nothing about the step size
    // the solution allows: do not let it shrink the next one.
    h_ = std::min(opt_.max_step_s, capped ? std::max(h_, hs * fac) : hs * fac);
  }

  bool Diverged() const {
    bool finite = true;
    for (double v : y1_) finite = finite && std::isfinite(v);
    return !finite || std::abs(y1_[kOmega]) > 1e6 || std::abs(y1_[kIq]) > 1e6 ||
           std::abs(y1_[kTheta]) > 1e9;
  }

  static double Hermite(double a, double b, double fa, double fb, double h_step, double u) {
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * a + (u3 - 2 * u2 + u) * h_step * fa + (-2 * u3 + 3 * u2) * b +
           (u3 - u2) * h_step * fb;
  }

  bool HiddenCrossing(double h_step) const {
    const State &a = y_, &fa = k1_, &b = y1_, &fb = k7_;
    const double bs = model_.static_friction();
    for (int k = 1; k < 8; ++k) {
      const double u = k / 8.0;
      if (!ph_.stuck) {
        if (ph_.dir * a[kOmega] > 0.0 && ph_.dir * b[kOmega] > 0.0 &&
            ph_.dir * Hermite(a[kOmega], b[kOmega], fa[kOmega], fb[kOmega], h_step, u) < 0.0) {
          return true;
        }
      } else {
        State m = a;
        m[kId] = Hermite(a[kId], b[kId], fa[kId], fb[kId], h_step, u);
        m[kIq] = Hermite(a[kIq], b[kIq], fa[kIq], fb[kIq], h_step, u);
        if (bs - std::abs(model_.NetTorque(b)) > 0.0 && bs - std::abs(model_.NetTorque(m)) < 0.0) {
          return true;
        }
      }
    }
    return false;
  }

  // False position (Illinois, engine/common/roots.hpp) on the step size for g crossing zero
  // inside (0, h_full] of the step from (y_, k1_).
  template <typename G>
  std::pair<double, State> Locate(double h_full, double g0, double g1, const G& g_of) {
    State ym = y1_, km;
    const auto root = FindRootIllinois(
        [&](double hm) {
          stepper_.Step(y_, k1_, hm, ph_, ym, km);
          return g_of(ym);
        },
        0.0, h_full, g0, g1, 80,
        [&](double, double gm, double a, double b) {
          return std::abs(gm) <= 1e-13 || (b - a) <= 1e-15 * std::max(1.0, t_);
        });
    return std::make_pair(root.evaluations > 0 ? root.x : h_full, ym);
  }

  void LogEvent(double t_ev, FrictionEvent::Kind kind, double theta, double tnet) {
    if (res_.friction_events.size() < kMaxLoggedFrictionEvents) {
      res_.friction_events.push_back({t_ev, kind, theta, tnet});
    }
  }

  // Stick (ω reaches 0 with |net torque| < Bs), reversal, or breakaway (|net torque| reaches Bs)
  // inside the accepted step: moves to the event and switches the phase.
  EventOutcome FrictionEvents(double hs) {
    if (model_.ideal() || sum_.stick_events + sum_.breakaway_events >= kMaxFrictionEvents)
      return EventOutcome::kNone;
    if (!ph_.stuck) {
      const double g0 = ph_.dir * y_[kOmega];
      const double g1 = ph_.dir * y1_[kOmega];
      // Left rest and came back within one step (only right after a breakaway): retry shorter.
      if (g1 < 0.0 && g0 <= 0.0) return EventOutcome::kRetry;
      if (!(g1 < 0.0 && g0 > 0.0)) return EventOutcome::kNone;
      auto [he, ye] = Locate(hs, g0, g1, [&](const State& s) { return ph_.dir * s[kOmega]; });
      const double t_ev = t_ + he;
      ye[kOmega] = 0.0;
      const double tnet = model_.NetTorque(ye);
      if (std::abs(tnet) < model_.static_friction()) {
        ph_.stuck = true;
        ++sum_.stick_events;
        LogEvent(t_ev, FrictionEvent::Kind::kStick, ye[kTheta], tnet);
      } else {
        ph_.dir = tnet > 0.0 ? 1 : -1;
        ++sum_.breakaway_events;
        LogEvent(t_ev, FrictionEvent::Kind::kReversal, ye[kTheta], tnet);
      }
      Observe(t_ev, ye, he);
      t_ = t_ev;
      y_ = ye;
      return EventOutcome::kEvent;
    }
    const double bs = model_.static_friction();
    const double g1 = bs - std::abs(model_.NetTorque(y1_));
    if (!(g1 <= 0.0)) return EventOutcome::kNone;
    const double g0 = bs - std::abs(model_.NetTorque(y_));
    auto [he, ye] =
        Locate(hs, g0, g1, [&](const State& s) { return bs - std::abs(model_.NetTorque(s)); });
    const double tnet = model_.NetTorque(ye);
    ph_.stuck = false;
    ph_.dir = tnet > 0.0 ? 1 : -1;
    ++sum_.breakaway_events;
    LogEvent(t_ + he, FrictionEvent::Kind::kBreakaway, ye[kTheta], tnet);
    Observe(t_ + he, ye, he);
    t_ += he;
    y_ = ye;
    return EventOutcome::kEvent;
  }

  // Accepts the step; at a tick runs the discrete controller, at an output time takes a sample.
  void Advance(bool capped, double t_stop, double hs) {
    t_ = capped ? t_stop : t_ + hs;
    y_ = y1_;
    k1_ = k7_;
    Observe(t_, y_, hs);
    if (!capped) return;
    if (model_.discrete() && t_ == TickTime(tick_k_)) {
      model_.Tick(y_);
      ++tick_k_;
      model_.Rhs(y_, ph_, k1_);
    }
    if (t_ == OutTime(out_k_)) {
      res_.series.push_back(MakeSample(t_, y_));
      ++out_k_;
      Report(t_ / t_end_);
    }
  }

  void Finish() {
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

  // Position mode is tracked at every accepted step against the set point; the other modes settle
  // toward their final position, known only at the end (output samples are used).
  void Settling() {
    if (track_band_) {
      if (inside_after_outside_)
        sum_.settling_time_s = last_outside_s_ < 0.0 ? 0.0 : first_inside_s_;
      return;
    }
    const double band_final =
        std::max(spec_.settling_band_fraction *
                     std::abs(sum_.target_position_rad - spec_.initial_position_rad),
                 1e-9);
    std::optional<double> settle = 0.0;
    const auto& series = res_.series;
    for (size_t i = 0; i < series.size(); ++i) {
      if (std::abs(series[i].position_rad - sum_.target_position_rad) > band_final) {
        settle = i + 1 < series.size() ? std::optional<double>(series[i + 1].t_s) : std::nullopt;
      }
    }
    sum_.settling_time_s = settle;
  }

  // Energy balance over the run from the quadrature states.
  void Energy() {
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

  // Linear stability about the target equilibrium (position mode) or the final state.
  LinearStability Stability() const {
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

  void Warnings() {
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
      w.push_back(
          Format("the linearised closed loop is not stable (largest pole real part %.4g 1/s)",
                 sum_.stability.max_real_part_per_s));
    }
    if (!spec_.winch.InertiaFromGeometry() && spec_.winch.InertiaKgM2() > 1e-3) {
      w.push_back("the winch inertia was set to " + Format("%.6g", spec_.winch.InertiaKgM2()) +
                  " kg m^2, far above what a 12.91 g, 0.25 in winch can have (the thesis' "
                  "printed 0.66164 reads as kg mm^2)");
    }
  }

  std::string SummaryText() const {
    std::string s = std::string(MotorModeName(spec_.mode)) + " mode";
    if (model_.ideal()) s += " (ideal motor)";
    if (model_.discrete()) s += ", ODrive discrete loop";
    s += Format(", %.6g s", t_) + ": final position " + Format("%.6g rad", sum_.final_position_rad);
    if (spec_.mode == MotorMode::kPosition)
      s += Format(" (error %.3g rad)", sum_.final_position_error_rad);
    s += sum_.settling_time_s ? Format(", settled at %.4g s", *sum_.settling_time_s)
                              : ", not settled";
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

  const MotorRunSpec& spec_;
  const ProgressCallback& progress_;
  Model model_;
  const IntegratorOptions& opt_;
  Stepper stepper_;
  const double t_end_, ts_;
  const bool track_band_;
  const double band_;
  MotorRunResult res_;
  MotorRunSummary& sum_ = res_.summary;
  LimitTracker lim_current_{{"safe_current", "A", spec_.limits.safe_current_a}};
  LimitTracker lim_regen_cont_{{"regen_continuous", "W", spec_.limits.regen_continuous_w}};
  LimitTracker lim_regen_peak_{{"regen_peak", "W", spec_.limits.regen_peak_w}};
  LimitTracker lim_supply_{{"supply_power", "W", spec_.limits.supply_power_w}};
  State y_{}, y_start_{}, k1_{}, y1_{}, k7_{};
  Phase ph_;
  double t_ = 0.0, h_ = 0.0, err_prev_ = 1e-4;
  long out_k_ = 1, tick_k_ = 1;
  bool failed_ = false;
  double last_outside_s_ = -1.0, first_inside_s_ = 0.0;
  bool inside_after_outside_ = true;
  double last_reported_ = -1.0;
};

}  // namespace

MotorRunResult RunMotor(const MotorRunSpec& spec, const ProgressCallback& progress,
                        FieldErrors* errors) {
  FieldErrors e = spec.Validate();
  if (!e.empty()) {
    MotorRunResult res;
    res.verdict.message = "invalid spec: " + e.front().path + " " + e.front().message;
    if (errors) *errors = std::move(e);
    return res;
  }
  return MotorRun(spec, progress).Run();
}

}  // namespace cablessail::engine::motor
