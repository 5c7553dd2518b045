// Internal to the motor simulation (engine/motor/motor_*.cpp): the plant and controller of
// motor_sim.hpp as a right-hand side over one state vector, and its Dormand-Prince step. The
// stepper loop that drives it is motor_run.hpp; the physics is documented in motor_sim.hpp.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "engine/common/dormand_prince.hpp"
#include "engine/motor/motor_sim.hpp"

namespace cablessail::engine::motor::detail {

// Ascending coefficients c0 + c1 x + ... at x.
inline double Horner(const std::vector<double>& c, double x) {
  double acc = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) acc = acc * x + *it;
  return acc;
}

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

}  // namespace cablessail::engine::motor::detail
