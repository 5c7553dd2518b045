// Design searches over an expensive, possibly undefined model: the feasibility boundary along one
// variable, the constrained optimum over several, and the FORM reliability index. Pure numerics
// over a batch callback (the jobs layer turns a point into specs of other kinds, runs them in
// parallel and memoises them); no JSON, no threads of its own.
//
// A design point x is judged by an Evaluation: each constraint's scaled margin (>= 0 holds; null
// when the model gave no number, e.g. no tension reaches the torque, or when the constraint is
// pass/fail only), whether every constraint holds, and the goal's value. Undefined values never
// stop a search: they make the point infeasible and the methods step around them.
//
// Methods (why: docs/design_search.md):
//   FindBoundary  one variable: bracket on a grid, then Brent's safeguarded interpolation on the
//                 continuous margin where one exists (R. P. Brent 1973 ch. 4), k-section on the
//                 feasibility flip where the constraints are pass/fail or undefined.
//   Optimize      several variables: NLopt's COBYLA (M. J. D. Powell 1994) in [0, 1]^n scaling,
//                 undefined margins as a fixed violation, the best feasible point seen returned.
//   RunForm       FORM: HL-RF iteration (Hasofer & Lind 1974, Rackwitz & Fiessler 1978) in
//                 standard normal space with forward differences of step kFormStepU, a
//                 step-halving guard where g is undefined; Boost.Math for Phi and the quantiles.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace cablessail::engine::search {

// One design variable. Bounds for boundary and optimum searches; `distribution` for FORM.
struct Distribution {
  enum class Kind { kNormal, kLognormal, kUniform, kTruncatedNormal } kind = Kind::kNormal;
  double mean = 0.0, sd = 1.0;  // of x itself (lognormal: of x, not of ln x)
  double min = 0.0, max = 0.0;  // uniform support; truncated_normal truncation
};

struct Variable {
  std::string name;
  double min = 0.0, max = 1.0;
  bool integer = false;
  std::optional<double> start;
  std::optional<Distribution> distribution;
};

struct Evaluation {
  std::vector<std::optional<double>> margins;  // per constraint, scaled; >= 0 holds; null: none
  std::vector<std::optional<double>> values;   // per constraint, the raw result (for sensitivity)
  std::vector<bool> holds;                     // per constraint
  bool feasible = false;                       // every constraint holds
  std::optional<double> objective;             // to be minimised (the caller negates a maximum)
};

// Evaluates every point of the batch (in parallel if it can); may throw (Cancelled).
using BatchEvaluator =
    std::function<std::vector<Evaluation>(const std::vector<std::vector<double>>& points)>;

struct Options {
  double tolerance = 1e-5;    // relative, on the variables (boundary: bracket width / |x|)
  int max_evaluations = 500;  // design points, including the sensitivity differences
  int parallel = 1;           // points a batch may hold usefully (the threads behind it)
};

// Forward-difference step of the FORM gradient in standard normal space (units of sigma).
inline constexpr double kFormStepU = 1e-3;
// Forward-difference step of the sensitivities, as a fraction of each variable's range.
inline constexpr double kSensitivityStep = 1e-4;

// g(x): the smallest scaled margin when every constraint without a number (pass/fail, or a null
// result) holds; nullopt otherwise, or when no constraint has a number.
std::optional<double> LimitState(const Evaluation& e);

struct SearchResult {
  std::vector<double> x;  // the answer (boundary: its feasible side; optimum: best feasible)
  Evaluation at;          // its evaluation
  bool found = false;     // a feasible point was seen (else x is the least infeasible one)
  bool converged = false;
  double tolerance_reached = 0.0;  // boundary: relative bracket width; optimum: NLopt's xtol
  std::string method;              // brent | bisection | bound | cobyla
  std::string message;
  // Boundary: the infeasible side of the final bracket (empty when the answer is a bound).
  std::vector<double> other_side;
  std::optional<Evaluation> other_side_at;
};

// Along variable `index` with the others fixed at `x0`: `feasible_above` true finds the smallest
// feasible value (feasible above the flip, e.g. the smallest passing radius), false the largest.
// Returns the bound itself when it is feasible. `evaluations` counts the points evaluated.
SearchResult FindBoundary(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                          std::vector<double> x0, int index, bool feasible_above,
                          const Options& options, int& evaluations);

// Minimises the evaluation's objective subject to every margin >= 0 within the bounds.
SearchResult Optimize(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                      const Options& options, int& evaluations);

// d objective / d x_i and d values[j] / d x_i at x by forward differences of kSensitivityStep x
// range, stepped into the box (one batch of n points). Entries are nullopt where undefined.
struct Sensitivity {
  std::vector<std::optional<double>> objective;            // per variable
  std::vector<std::vector<std::optional<double>>> values;  // [constraint][variable]
  std::vector<Evaluation> stepped;                         // the n evaluations made
};
Sensitivity Sensitivities(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                          const std::vector<double>& x, const Evaluation& at, int& evaluations);

// x = T(u) for one variable's distribution (u standard normal), by Boost.Math's quantiles.
double FromStandardNormal(const Distribution& d, double u);
// Phi(z), the standard normal CDF.
double NormalCdf(double z);

struct FormResult {
  double beta = 0.0;  // signed: negative when the median design already fails
  double probability_of_failure = 1.0;
  std::vector<double> u, x;        // design point in standard normal and physical space
  std::vector<double> importance;  // alpha_i^2, summing to 1
  Evaluation at;
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;  // |g| at the design point, scaled as the margins
  std::string message;
};

// The most probable failure point: min |u| subject to g(T(u)) = 0, with failure = g < 0 or
// undefined. Every variable needs a distribution.
FormResult RunForm(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                   const Options& options, int& evaluations);

}  // namespace cablessail::engine::search
