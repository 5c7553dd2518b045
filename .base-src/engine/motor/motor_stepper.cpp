// The motor run's stepper loop (see motor_run.hpp): initial state, Dormand-Prince steps landing
// on output times and controller ticks, step-size control, divergence, friction events located
// inside a step, the observer and the output samples.
#include <cmath>
#include <limits>
#include <utility>

#include "engine/common/roots.hpp"
#include "engine/motor/motor_run.hpp"

namespace cablessail::engine::motor::detail {
namespace {

// A run has diverged (and fails with the time) past any of these. Each is orders of magnitude
// beyond what the hardware can do, so no physical run reaches them, yet far enough below
// overflow that the failure is reported with a time instead of as NaNs:
//   speed 1e6 rad/s: over 1,000x the D6374's no-load speed at its 48 V rating
//     (Kv 150 rpm/V x 48 V = 7,200 rpm = 754 rad/s; thesis Table 5.2, motor_params.cpp);
//   current 1e6 A: over 10,000x its 70 A current rating (Table 5.2);
//   position 1e9 rad: 1.6e8 turns, thousands of km of cable on the winch, where a run winds
//     centimetres; θ still resolves 1e-7 rad there (the ulp of 1e9 is 1.2e-7).
constexpr double kDivergedSpeedRadS = 1e6;
constexpr double kDivergedCurrentA = 1e6;
constexpr double kDivergedPositionRad = 1e9;

}  // namespace

bool MotorRun::Start() {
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

MotorSample MotorRun::MakeSample(double t, const State& s) const {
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

void MotorRun::Observe(double t, const State& s, double dt) {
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

double MotorRun::OutTime(long k) const {
  return std::min(t_end_, static_cast<double>(k) * spec_.output_dt_s);
}

double MotorRun::TickTime(long k) const { return static_cast<double>(k) * ts_; }

void MotorRun::Report(double fraction) {
  if (!progress_ || !(fraction > last_reported_)) return;
  last_reported_ = fraction;
  if (!progress_(fraction)) throw Cancelled{};
}

void MotorRun::Fail(std::string message) {
  res_.verdict.message = std::move(message);
  failed_ = true;
}

void MotorRun::Integrate() {
  const long n_out = static_cast<long>(std::llround(std::ceil(t_end_ / spec_.output_dt_s - 1e-9)));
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

void MotorRun::Reject(double err, double hs) {
  ++sum_.rejected_steps;
  const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
  h_ = hs * fac;
}

void MotorRun::NextStepSize(double err, double hs, bool capped) {
  const double e = std::max(err, 1e-10);
  double fac = 0.9 * std::pow(e, -0.17) * std::pow(err_prev_, 0.04);
  fac = std::clamp(fac, 0.2, 5.0);
  err_prev_ = e;
  // A step shortened to land on an output time or tick says nothing about the step size
  // the solution allows: do not let it shrink the next one.
  h_ = std::min(opt_.max_step_s, capped ? std::max(h_, hs * fac) : hs * fac);
}

bool MotorRun::Diverged() const {
  bool finite = true;
  for (double v : y1_) finite = finite && std::isfinite(v);
  return !finite || std::abs(y1_[kOmega]) > kDivergedSpeedRadS ||
         std::abs(y1_[kIq]) > kDivergedCurrentA || std::abs(y1_[kTheta]) > kDivergedPositionRad;
}

double MotorRun::Hermite(double a, double b, double fa, double fb, double h_step, double u) {
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * a + (u3 - 2 * u2 + u) * h_step * fa + (-2 * u3 + 3 * u2) * b +
         (u3 - u2) * h_step * fb;
}

bool MotorRun::HiddenCrossing(double h_step) const {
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

template <typename G>
std::pair<double, State> MotorRun::Locate(double h_full, double g0, double g1, const G& g_of) {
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

void MotorRun::LogEvent(double t_ev, FrictionEvent::Kind kind, double theta, double tnet) {
  if (res_.friction_events.size() < kMaxLoggedFrictionEvents) {
    res_.friction_events.push_back({t_ev, kind, theta, tnet});
  }
}

MotorRun::EventOutcome MotorRun::FrictionEvents(double hs) {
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

void MotorRun::Advance(bool capped, double t_stop, double hs) {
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

}  // namespace cablessail::engine::motor::detail
