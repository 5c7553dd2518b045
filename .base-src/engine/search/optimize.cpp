// Several variables: NLopt's COBYLA on the box scaled to [0, 1]^n, one inequality constraint per
// margin (NLopt's fc(x) <= 0 is -margin). An undefined margin counts as a violation of 1 (the
// margins are scaled by their limits, so 1 is "the limit again beyond it") and an undefined
// objective as the worst seen, so the linear models stay finite and the search steps back into
// the defined region. Points are memoised by their (snapped) coordinates: COBYLA asks for the
// objective and the constraints at the same x, and a revisited point costs nothing. The answer
// is the best feasible point seen, not NLopt's last iterate.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <nlopt.hpp>

#include "engine/search/search.hpp"

namespace cablessail::engine::search {
namespace {

class CobylaProblem {
 public:
  CobylaProblem(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                const Options& options, int& evaluations)
      : evaluate_(evaluate), vars_(variables), options_(options), evaluations_(evaluations) {}

  std::vector<double> Physical(const double* s) const {
    std::vector<double> x(vars_.size());
    for (size_t i = 0; i < vars_.size(); ++i) {
      const auto& v = vars_[i];
      x[i] = v.min + std::clamp(s[i], 0.0, 1.0) * (v.max - v.min);
      if (v.integer) x[i] = std::round(x[i]);
    }
    return x;
  }

  const Evaluation& At(const std::vector<double>& x) {
    auto it = cache_.find(x);
    if (it != cache_.end()) return it->second;
    if (evaluations_ >= options_.max_evaluations) throw nlopt::forced_stop();
    Store(x, evaluate_({x}).at(0));
    return cache_.at(x);
  }

  // The points not seen yet, in one batch (evaluated in parallel by the caller's evaluator).
  void AtBatch(const std::vector<std::vector<double>>& xs) {
    std::vector<std::vector<double>> fresh;
    for (const auto& x : xs) {
      if (!cache_.count(x) && std::find(fresh.begin(), fresh.end(), x) == fresh.end())
        fresh.push_back(x);
    }
    if (fresh.empty()) return;
    const auto es = evaluate_(fresh);
    for (size_t i = 0; i < fresh.size(); ++i) Store(fresh[i], es[i]);
  }

  std::vector<Evaluation> Batch(const std::vector<std::vector<double>>& xs) {
    AtBatch(xs);
    std::vector<Evaluation> out;
    for (const auto& x : xs) out.push_back(cache_.at(x));
    return out;
  }

  const Evaluation* Seen(const std::vector<double>& x) const {
    auto it = cache_.find(x);
    return it == cache_.end() ? nullptr : &it->second;
  }

  std::vector<double> Scaled(const std::vector<double>& x) const {
    std::vector<double> s(x.size());
    for (size_t i = 0; i < x.size(); ++i)
      s[i] = (x[i] - vars_[i].min) / (vars_[i].max - vars_[i].min);
    return s;
  }

  double Objective(const double* s) {
    return Guarded(0.0, [&] {
      const Evaluation& e = At(Physical(s));
      const double f = e.objective ? *e.objective : worst_.value_or(0.0);
      return f / scale_.value_or(1.0);
    });
  }

  void Constraints(unsigned m, double* out, const double* s) {
    std::fill(out, out + m, 1.0);
    Guarded(0.0, [&] {
      const Evaluation& e = At(Physical(s));
      for (unsigned j = 0; j < m && j < e.margins.size(); ++j) {
        if (e.margins[j]) {
          out[j] = -*e.margins[j];
        } else {
          out[j] = e.holds[j] ? -1.0 : 1.0;
        }
      }
      return 0.0;
    });
  }

  // Keeps the best feasible point (lowest objective), else the least infeasible.
  void Consider(const std::vector<double>& x, const Evaluation& e) {
    const double violation = Violation(e);
    const bool better =
        !best_ ||
        (e.feasible &&
         (!best_->second.feasible ||
          e.objective.value_or(std::numeric_limits<double>::infinity()) <
              best_->second.objective.value_or(std::numeric_limits<double>::infinity()))) ||
        (!e.feasible && !best_->second.feasible && violation < Violation(best_->second));
    if (better) best_ = std::make_pair(x, e);
  }

  static double Violation(const Evaluation& e) {
    double v = 0.0;
    for (size_t j = 0; j < e.margins.size(); ++j) {
      if (e.margins[j]) {
        v += std::max(0.0, -*e.margins[j]);
      } else if (!e.holds[j]) {
        v += 1.0;
      }
    }
    return v;
  }

  void Store(const std::vector<double>& x, Evaluation e) {
    ++evaluations_;
    if (e.objective && std::isfinite(*e.objective)) {
      if (!scale_) scale_ = std::max(std::abs(*e.objective), 1e-300);
      worst_ = std::max(worst_.value_or(*e.objective), *e.objective);
    }
    Consider(x, e);
    cache_.emplace(x, std::move(e));
  }

  std::exception_ptr error;
  nlopt::opt* opt = nullptr;
  std::optional<std::pair<std::vector<double>, Evaluation>> best_;

 private:
  template <typename F>
  double Guarded(double fallback, F f) {
    if (error || stopped_) return fallback;
    try {
      return f();
    } catch (const nlopt::forced_stop&) {
      stopped_ = true;
    } catch (...) {
      error = std::current_exception();
    }
    if (opt != nullptr) opt->force_stop();
    return fallback;
  }

  const BatchEvaluator& evaluate_;
  const std::vector<Variable>& vars_;
  const Options& options_;
  int& evaluations_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::optional<double> scale_, worst_;
  bool stopped_ = false;
};

double ObjectiveThunk(unsigned, const double* s, double*, void* data) {
  return static_cast<CobylaProblem*>(data)->Objective(s);
}

void ConstraintThunk(unsigned m, double* out, unsigned, const double* s, double*, void* data) {
  static_cast<CobylaProblem*>(data)->Constraints(m, out, s);
}

std::string ResultText(nlopt::result r) {
  switch (r) {
    case nlopt::XTOL_REACHED:
      return "COBYLA's trust region shrank below the tolerance";
    case nlopt::FTOL_REACHED:
      return "the objective changed less than the tolerance";
    case nlopt::SUCCESS:
      return "COBYLA converged";
    case nlopt::MAXEVAL_REACHED:
      return "stopped at max_evaluations";
    default:
      return "COBYLA stopped (" + std::to_string(static_cast<int>(r)) + ")";
  }
}

std::vector<std::vector<double>> Seeds(const std::vector<Variable>& vars,
                                       const CobylaProblem& problem) {
  const size_t n = vars.size();
  std::vector<std::vector<double>> scaled{std::vector<double>(n, 0.5)};
  if (n <= 3) {
    for (unsigned mask = 0; mask < (1u << n); ++mask) {
      std::vector<double> s(n);
      for (size_t i = 0; i < n; ++i) s[i] = (mask >> i) & 1u ? 1.0 : 0.0;
      scaled.push_back(s);
    }
  } else {
    for (size_t i = 0; i < n; ++i) {
      for (double end : {0.0, 1.0}) {
        std::vector<double> s(n, 0.5);
        s[i] = end;
        scaled.push_back(s);
      }
    }
  }
  std::vector<std::vector<double>> out;
  for (const auto& s : scaled) out.push_back(problem.Physical(s.data()));
  return out;
}

// COBYLA's last iterate satisfies the constraints only to its own accuracy (e.g. T = 80.000001
// for T <= 80), so it is often just infeasible while the best feasible point seen is an earlier,
// worse iterate. The segment from that point to the last iterate is searched for its feasibility
// flip (FindBoundary on t in [0, 1]: Brent on the margin), which lands on the constraint from the
// feasible side; every point goes through the problem, so the best is kept as always.
void PolishTowards(CobylaProblem& problem, const std::vector<double>& last,
                   const std::vector<Variable>& vars, const Options& options, int& evaluations) {
  const Evaluation* at_last = problem.Seen(last);
  if (!problem.best_ || !problem.best_->second.feasible || at_last == nullptr ||
      at_last->feasible || last == problem.best_->first)
    return;
  const std::vector<double> from = problem.best_->first;
  const BatchEvaluator along = [&](const std::vector<std::vector<double>>& ts) {
    std::vector<std::vector<double>> xs;
    for (const auto& t : ts) {
      std::vector<double> x(from.size());
      for (size_t i = 0; i < x.size(); ++i) {
        x[i] = from[i] + t[0] * (last[i] - from[i]);
        if (vars[i].integer) x[i] = std::round(x[i]);
      }
      xs.push_back(x);
    }
    return problem.Batch(xs);
  };
  Options o = options;
  o.max_evaluations = options.max_evaluations - evaluations;
  if (o.max_evaluations < 3) return;
  int n = 0;
  const std::vector<Variable> t{{"t", 0.0, 1.0, false, std::nullopt, std::nullopt}};
  FindBoundary(along, t, {0.0}, 0, false, o, n);
}

}  // namespace

SearchResult Optimize(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                      const Options& options, int& evaluations) {
  const unsigned n = static_cast<unsigned>(variables.size());
  CobylaProblem problem(evaluate, variables, options, evaluations);
  // The number of constraints is the evaluation's: ask for the start point first.
  std::vector<double> s0(n);
  for (unsigned i = 0; i < n; ++i) {
    const auto& v = variables[i];
    s0[i] = v.start ? (*v.start - v.min) / (v.max - v.min) : 0.5;
  }
  const unsigned m = static_cast<unsigned>(problem.At(problem.Physical(s0.data())).margins.size());
  // An infeasible start (often undefined: no number, so no direction for COBYLA's linear models)
  // is replaced by the best of a seed batch: the centre and the corners of the box (n <= 3), else
  // the centre and the 2n face centres, evaluated in parallel.
  if (!problem.best_->second.feasible) problem.AtBatch(Seeds(variables, problem));
  s0 = problem.Scaled(problem.best_->first);
  nlopt::opt opt(nlopt::LN_COBYLA, n);
  problem.opt = &opt;
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  opt.set_min_objective(ObjectiveThunk, &problem);
  if (m > 0) opt.add_inequality_mconstraint(ConstraintThunk, &problem, std::vector<double>(m, 0.0));
  opt.set_xtol_abs(std::vector<double>(n, options.tolerance));
  opt.set_initial_step(std::vector<double>(n, 0.25));
  // Our budget counts distinct points; NLopt's counts calls, revisits included.
  opt.set_maxeval(10 * std::max(1, options.max_evaluations));
  SearchResult r;
  r.method = "cobyla";
  nlopt::result code = nlopt::FAILURE;
  try {
    double f = 0.0;
    code = opt.optimize(s0, f);
  } catch (const nlopt::forced_stop&) {
    code = nlopt::FORCED_STOP;
  } catch (const std::exception& e) {
    r.message = std::string("NLopt: ") + e.what() + "; ";
  }
  if (problem.error) std::rethrow_exception(problem.error);
  PolishTowards(problem, problem.Physical(s0.data()), variables, options, evaluations);
  const bool stopped_at_budget = evaluations >= options.max_evaluations;
  r.x = problem.best_->first;
  r.at = problem.best_->second;
  r.found = r.at.feasible;
  r.converged = r.found && code > 0 && code != nlopt::MAXEVAL_REACHED && !stopped_at_budget;
  r.tolerance_reached = options.tolerance;
  r.message += stopped_at_budget ? std::string("stopped at max_evaluations") : ResultText(code);
  if (!r.found) r.message += "; no feasible point was found: the least infeasible one is given";
  return r;
}

Sensitivity Sensitivities(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                          const std::vector<double>& x, const Evaluation& at, int& evaluations) {
  const size_t n = variables.size();
  std::vector<std::vector<double>> points;
  std::vector<double> steps;
  for (size_t i = 0; i < n; ++i) {
    const auto& v = variables[i];
    double h = v.integer ? 1.0 : kSensitivityStep * (v.max - v.min);
    if (x[i] + h > v.max) h = -h;
    auto p = x;
    p[i] += h;
    points.push_back(p);
    steps.push_back(h);
  }
  Sensitivity s;
  s.stepped = evaluate(points);
  evaluations += static_cast<int>(n);
  s.values.assign(at.values.size(), std::vector<std::optional<double>>(n));
  for (size_t i = 0; i < n; ++i) {
    const Evaluation& e = s.stepped[i];
    if (at.objective && e.objective)
      s.objective.push_back((*e.objective - *at.objective) / steps[i]);
    else
      s.objective.push_back(std::nullopt);
    for (size_t j = 0; j < at.values.size() && j < e.values.size(); ++j) {
      if (at.values[j] && e.values[j]) s.values[j][i] = (*e.values[j] - *at.values[j]) / steps[i];
    }
  }
  return s;
}

}  // namespace cablessail::engine::search
