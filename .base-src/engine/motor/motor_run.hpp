// Internal to the motor simulation: one run of motor_sim.hpp's model. The stepper loop
// (motor_stepper.cpp: initial state, DOPRI5 steps and their control, friction events, the
// observer and the output samples) and the summary written at its end (motor_summary.cpp:
// settling, energy balance, linear stability, limits, warnings and the one-line text).
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "engine/motor/motor_model.hpp"
#include "engine/motor/motor_sim.hpp"

namespace cablessail::engine::motor::detail {

// Friction events located per run; past them friction is handled without events (a run that
// chatters between stick and slip would otherwise locate events for ever).
inline constexpr long kMaxFrictionEvents = 1'000'000;
// The settling band never shrinks below this (rad), so a zero-length move still has a band.
inline constexpr double kMinSettlingBandRad = 1e-9;

// One hardware rating (HardwareLimits) and how the run compares with it.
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

std::string Format(const char* fmt, double a);  // snprintf of one number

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
                       kMinSettlingBandRad)) {}

  MotorRunResult Run() {
    if (!Start()) return std::move(res_);
    Integrate();
    Finish();
    return std::move(res_);
  }

 private:
  enum class EventOutcome { kNone, kRetry, kEvent };

  // The stepper loop (motor_stepper.cpp).
  // Initial state and friction phase; false (with the verdict) if the model is not finite there.
  bool Start();
  MotorSample MakeSample(double t, const State& s) const;
  // Peaks, limits and (position mode) the settling band, at every accepted step and event.
  void Observe(double t, const State& s, double dt);
  double OutTime(long k) const;
  double TickTime(long k) const;
  void Report(double fraction);
  void Fail(std::string message);
  void Integrate();
  // Step control: shrink after a rejected step (error norm > 1).
  void Reject(double err, double hs);
  // Step size for the next step (PI controller, Gustafsson / Hairer DOPRI5 constants).
  void NextStepSize(double err, double hs, bool capped);
  bool Diverged() const;
  static double Hermite(double a, double b, double fa, double fb, double h_step, double u);
  bool HiddenCrossing(double h_step) const;
  // False position (Illinois, engine/common/roots.hpp) on the step size for g crossing zero
  // inside (0, h_full] of the step from (y_, k1_).
  template <typename G>
  std::pair<double, State> Locate(double h_full, double g0, double g1, const G& g_of);
  void LogEvent(double t_ev, FrictionEvent::Kind kind, double theta, double tnet);
  // Stick (ω reaches 0 with |net torque| < Bs), reversal, or breakaway (|net torque| reaches Bs)
  // inside the accepted step: moves to the event and switches the phase.
  EventOutcome FrictionEvents(double hs);
  // Accepts the step; at a tick runs the discrete controller, at an output time takes a sample.
  void Advance(bool capped, double t_stop, double hs);

  // The summary (motor_summary.cpp).
  void Finish();
  // Position mode is tracked at every accepted step against the set point; the other modes settle
  // toward their final position, known only at the end (output samples are used).
  void Settling();
  // Energy balance over the run from the quadrature states.
  void Energy();
  // Linear stability about the target equilibrium (position mode) or the final state.
  LinearStability Stability() const;
  void Warnings();
  std::string SummaryText() const;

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

}  // namespace cablessail::engine::motor::detail
