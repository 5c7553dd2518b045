#include "engine/prototype/prototype_compare.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <sstream>

#include "engine/boom/sweep.hpp"
#include "engine/common/roots.hpp"
#include "engine/fit/polyfit.hpp"
#include "engine/fit/sampling.hpp"

namespace cablessail::engine::prototype {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Sweep {
  std::vector<double> tension, delta, tip, x1;
  std::vector<boom::StaticsResult> results;
};

class Model {
 public:
  Model(const CompareSpec& spec, int& solves) : spec_(spec), solves_(solves) {
    load_.tendons.push_back({boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 0});
  }

  boom::StaticsResult Solve(double tension, const boom::StaticsResult* warm) {
    load_.tendons[0].tension_n = tension;
    ++solves_;
    return boom::SolveStatics(spec_.boom, load_, spec_.model, spec_.options, warm);
  }

  // Ascending Chebyshev sweep over (0, t_max); false (with message) if a point fails.
  bool RunSweep(double t_max, Sweep& sweep, std::string& message,
                const std::function<void()>& tick) {
    sweep = {};
    auto t = ChebyshevNodes(0.0, t_max, spec_.sweep_points);
    t.push_back(0.0);
    std::sort(t.begin(), t.end());
    bool ok = true;
    boom::SweepTension(spec_.boom, load_, 0, t, spec_.model, spec_.options,
                       [&](std::size_t i, const boom::StaticsResult& r) {
                         ++solves_;
                         if (!r.verdict.converged) {
                           std::ostringstream m;
                           m << boom::ModelName(spec_.model) << " did not converge at " << t[i]
                             << " N in the sweep: " << r.verdict.message;
                           message = m.str();
                           ok = false;
                           return false;
                         }
                         sweep.tension.push_back(t[i]);
                         sweep.delta.push_back(r.tendon_displacement_m[0]);
                         sweep.tip.push_back(r.tip_deflection_m);
                         sweep.x1.push_back(r.tip.position_m.x());
                         sweep.results.push_back(r);
                         tick();
                         return true;
                       });
    if (!ok) return false;
    return true;
  }

  // Lowest tension in the sweep range with q(T) = target, q evaluated on the model; `q_sweep`
  // holds q at the sweep points. Illinois false position (engine/common/roots.hpp) between the
  // bracketing sweep points.
  ModelPoint SolveFor(const Sweep& sweep, const std::vector<double>& q_sweep, double target,
                      const std::function<double(const boom::StaticsResult&, double)>& q,
                      const char* what) {
    ModelPoint p;
    size_t i = 0;
    while (i + 1 < q_sweep.size() && !((q_sweep[i] - target) * (q_sweep[i + 1] - target) <= 0.0))
      ++i;
    if (i + 1 >= q_sweep.size()) {
      std::ostringstream m;
      m << what << " " << target << " is not reached within 0-" << sweep.tension.back() << " N";
      p.message = m.str();
      return p;
    }
    const double a = sweep.tension[i], b = sweep.tension[i + 1];
    const double fa = q_sweep[i] - target, fb = q_sweep[i + 1] - target;
    const boom::StaticsResult* warm = &sweep.results[i];
    boom::StaticsResult best = sweep.results[std::abs(fa) < std::abs(fb) ? i : i + 1];
    double best_t = std::abs(fa) < std::abs(fb) ? a : b,
           best_f = std::min(std::abs(fa), std::abs(fb));
    const double scale = std::max(std::abs(target), 1e-9);
    bool failed = false;
    if (best_f > 1e-12 * scale && b - a > 1e-13 * (1.0 + b)) {
      FindRootIllinois(
          [&](double t) {
            auto r = Solve(t, warm);
            if (!r.verdict.converged) {
              failed = true;
              return 0.0;  // stops the search (done below)
            }
            const double f = q(r, t) - target;
            if (std::abs(f) < best_f) {
              best_f = std::abs(f);
              best_t = t;
              best = std::move(r);
            }
            return f;
          },
          a, b, fa, fb, 60,
          [&](double, double, double lo, double hi) {
            return failed || !(best_f > 1e-12 * scale && hi - lo > 1e-13 * (1.0 + hi));
          });
    }
    if (failed) {
      p.message = std::string("statics did not converge while solving for ") + what;
      return p;
    }
    p.solved = true;
    p.tension_n = best_t;
    p.motor_rad = best.tendon_displacement_m[0] / spec_.winch_radius_m;
    p.tip_deflection_m = best.tip_deflection_m;
    p.x1_m = best.tip.position_m.x();
    p.torque_nm = best_t * spec_.winch_radius_m;
    return p;
  }

  ModelPoint AtTension(const Sweep& sweep, double tension) {
    ModelPoint p;
    size_t i = 0;
    while (i + 1 < sweep.tension.size() && sweep.tension[i + 1] <= tension) ++i;
    auto r = Solve(tension, &sweep.results[i]);
    if (!r.verdict.converged) {
      p.message = "statics did not converge at " + std::to_string(tension) + " N";
      return p;
    }
    p.solved = true;
    p.tension_n = tension;
    p.motor_rad = r.tendon_displacement_m[0] / spec_.winch_radius_m;
    p.tip_deflection_m = r.tip_deflection_m;
    p.x1_m = r.tip.position_m.x();
    p.torque_nm = tension * spec_.winch_radius_m;
    return p;
  }

 private:
  const CompareSpec& spec_;
  int& solves_;
  boom::StaticsLoad load_;
};

PolyRelation Fit(const std::vector<double>& x, const std::vector<double>& y, int order) {
  FieldErrors errors;
  auto f = FitPolynomial(x, y, order, errors);
  if (!f) return {};
  return {f->coefficients, f->r2};
}

}  // namespace

FieldErrors CompareSpec::Validate() const {
  FieldErrors errors;
  boom::StaticsLoad load;
  load.tendons.push_back(
      {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, sweep_max_tension_n});
  for (auto e : boom::ValidateStatics(boom, load, model, options)) {
    if (e.path.rfind("/load", 0) == 0) continue;
    errors.push_back(std::move(e));
  }
  if (!(winch_radius_m > 0.0)) errors.push_back({"/winch_radius_m", "must be > 0"});
  if (!(sweep_max_tension_n > 0.0)) errors.push_back({"/sweep_max_tension_n", "must be > 0"});
  if (sweep_points < fit_order + 1) errors.push_back({"/sweep_points", "must be > fit_order"});
  if (!(cable_free_length_m > 0.0)) errors.push_back({"/cable_free_length_m", "must be > 0"});
  for (size_t i = 0; i < set_points_rev.size(); ++i)
    if (!(set_points_rev[i] > 0.0))
      errors.push_back({"/set_points_rev/" + std::to_string(i), "must be > 0"});
  return errors;
}

namespace {

// Elastic cable law from the measurements (step 5 above): (s0, C) by linear least squares, then
// solved at each measured motor angle.
void FitElasticCable(const CompareSpec& spec, Model& model, const Sweep& sweep,
                     CompareResult& out) {
  const double rw = spec.winch_radius_m;
  auto& e = out.elastic;
  const size_t n = spec.measured.size();
  if (n >= 2) {
    double st = 0, ss = 0, stt = 0, sts = 0;
    bool ok = true;
    for (size_t i = 0; i < n; ++i) {
      const auto& m = out.at_measured_torques[i];
      if (!m.solved) ok = false;
      const double T = m.tension_n;
      const double s = rw * spec.measured[i].motor_rad - m.motor_rad * rw;
      e.stretch_m.push_back(s);
      st += T;
      ss += s;
      stt += T * T;
      sts += T * s;
    }
    const double N = static_cast<double>(n);
    const double det = N * stt - st * st;
    if (ok && det > 0.0 && stt > 0.0) {
      e.valid = true;
      e.compliance_m_per_n = (N * sts - st * ss) / det;
      e.slack_m = (ss - e.compliance_m_per_n * st) / N;
      e.ea_n = e.compliance_m_per_n > 0.0 ? spec.cable_free_length_m / e.compliance_m_per_n : 0.0;
      e.compliance_no_slack_m_per_n = sts / stt;
      double r1 = 0, r0 = 0;
      for (size_t i = 0; i < n; ++i) {
        const double T = out.at_measured_torques[i].tension_n;
        r1 += std::pow(e.stretch_m[i] - e.slack_m - e.compliance_m_per_n * T, 2);
        r0 += std::pow(e.stretch_m[i] - e.compliance_no_slack_m_per_n * T, 2);
      }
      e.stretch_rms_residual_m = std::sqrt(r1 / N);
      e.stretch_rms_residual_no_slack_m = std::sqrt(r0 / N);
      // Predict with the fitted law: Δl(T) + s0 + C T = r_w p at each measured motor angle.
      std::vector<double> q_sweep(sweep.tension.size());
      for (size_t k = 0; k < q_sweep.size(); ++k)
        q_sweep[k] = sweep.delta[k] + e.slack_m + e.compliance_m_per_n * sweep.tension[k];
      const double s0 = e.slack_m, c = e.compliance_m_per_n;
      auto q = [s0, c](const boom::StaticsResult& r, double t) {
        return r.tendon_displacement_m[0] + s0 + c * t;
      };
      double tip_ss = 0, tq_ss = 0;
      int used = 0;
      for (size_t i = 0; i < n; ++i) {
        const double target = rw * spec.measured[i].motor_rad;
        ModelPoint p;
        if (target <= q_sweep.front()) {
          p.solved = true;  // slack not yet taken up: no tension
          p.message = "winch travel within the fitted slack: zero tension";
        } else {
          p = model.SolveFor(sweep, q_sweep, target, q, "cable law");
        }
        if (p.solved) {
          tip_ss += std::pow(p.tip_deflection_m - spec.measured[i].tip_deflection_m, 2);
          tq_ss += std::pow(p.torque_nm - spec.measured[i].torque_nm, 2);
          ++used;
        }
        e.predicted.push_back(std::move(p));
      }
      e.tip_rms_residual_m = used ? std::sqrt(tip_ss / used) : 0.0;
      e.torque_rms_residual_nm = used ? std::sqrt(tq_ss / used) : 0.0;
      std::ostringstream m;
      m << "stretch = r_w p_measured − Δl(T_measured) fitted as s0 + C T over " << n
        << " measurements; EA = L_free / C with assumed L_free = " << spec.cable_free_length_m
        << " m (only C is identifiable)";
      e.message = m.str();
    } else {
      e.message =
          "cable fit needs >= 2 measurements with solved model points and distinct tensions";
    }
  } else {
    e.message = "no measurements: no cable fit";
  }
}

}  // namespace

CompareResult RunPrototypeCompare(const CompareSpec& spec, const ProgressCallback& progress) {
  CompareResult out;
  Model model(spec, out.solves);
  const double rw = spec.winch_radius_m;
  const double max_set = *std::max_element(spec.set_points_rev.begin(), spec.set_points_rev.end());
  const double needed_delta = max_set * kTwoPi * rw;
  auto check = [&](double fraction) {
    if (progress && !progress(fraction)) throw Cancelled{};
  };
  int ticks = 0;
  auto tick = [&] {
    if (++ticks % 32 == 0) check(std::min(0.6, 0.6 * ticks / (2.0 * spec.sweep_points)));
  };

  Sweep sweep;
  std::string message;
  double t_max = spec.sweep_max_tension_n;
  for (int attempt = 0;; ++attempt) {
    if (!model.RunSweep(t_max, sweep, message, tick)) {
      out.verdict = {false, out.solves, 0.0, message};
      return out;
    }
    if (sweep.delta.back() >= needed_delta || attempt == 4) break;
    t_max *= 2.0;
  }
  out.sweep_max_tension_n = t_max;
  out.sweep_tension_n = sweep.tension;
  for (double d : sweep.delta) out.sweep_motor_rad.push_back(d / rw);
  out.sweep_tip_m = sweep.tip;
  for (double t : sweep.tension) out.sweep_torque_nm.push_back(t * rw);
  out.tip_vs_torque = Fit(out.sweep_torque_nm, sweep.tip, spec.fit_order);
  out.torque_vs_motor = Fit(out.sweep_motor_rad, out.sweep_torque_nm, spec.fit_order);

  auto delta_of = [](const boom::StaticsResult& r, double) { return r.tendon_displacement_m[0]; };
  auto tip_of = [](const boom::StaticsResult& r, double) { return r.tip_deflection_m; };
  for (double rev : spec.set_points_rev) {
    const double p = rev * kTwoPi;
    out.at_set_points.push_back(
        model.SolveFor(sweep, sweep.delta, p * rw, delta_of, "cable change"));
    const double tau = EvaluatePolynomial(out.torque_vs_motor.coefficients, p);
    out.fitted_tip_at_set_points_m.push_back(
        EvaluatePolynomial(out.tip_vs_torque.coefficients, tau));
  }
  check(0.7);

  for (const auto& m : spec.measured)
    out.at_measured_torques.push_back(model.AtTension(sweep, m.torque_nm / rw));
  check(0.75);
  for (size_t i = 0; i < spec.measured.size() && i < spec.set_points_rev.size(); ++i) {
    auto point = model.SolveFor(sweep, sweep.tip, spec.measured[i].tip_deflection_m, tip_of,
                                "tip deflection");
    out.position_ratio.push_back(point.solved ? point.motor_rad / (spec.set_points_rev[i] * kTwoPi)
                                              : 0.0);
    out.stretch_points.push_back(std::move(point));
  }
  check(0.8);

  FitElasticCable(spec, model, sweep, out);
  out.verdict = {true, out.solves, 0.0, std::to_string(out.solves) + " statics solves"};
  check(1.0);
  return out;
}

}  // namespace cablessail::engine::prototype
