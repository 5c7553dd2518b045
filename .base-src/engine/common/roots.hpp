// Bracketing scalar root finders, side by side:
//   Brent's method (inverse quadratic interpolation and secant steps safeguarded by bisection;
//     R. P. Brent, "Algorithms for Minimization without Derivatives", 1973, ch. 4). Converges when
//     the bracket is narrower than x_tolerance (absolute, in the unit of x). The general choice.
//   Illinois false position (M. Dowell & P. Jarratt, BIT 11, 1971): regula falsi that halves the
//     value kept at an end retained twice. For callers whose f carries state they need at the
//     last point (a statics solve, an integrator step) and that stop on their own test.
#pragma once

#include <functional>
#include <string>

namespace cablessail::engine {

struct RootResult {
  double x = 0.0;       // the root estimate (the bracket end with the smaller |f|)
  double fx = 0.0;      // f(x)
  int evaluations = 0;  // calls of f made by the solver (the two bracket values not counted)
  bool converged = false;
  std::string message;
};

// f(a) = fa and f(b) = fb must have opposite signs (or one of them be zero); otherwise the result
// is not converged and says so. `f` may throw (e.g. Cancelled); the exception passes through.
RootResult FindRootBrent(const std::function<double(double)>& f, double a, double b, double fa,
                         double fb, double x_tolerance, int max_evaluations = 100);

// Illinois: evaluates f at the false-position point of [a, b] (the midpoint if that leaves the
// open bracket), updates the bracket and calls done(x, f(x), a, b) with the new bracket; stops
// when done returns true or after max_iterations. Returns the last point evaluated (x = b and
// evaluations = 0 if none), converged = done said so. fa, fb must have opposite signs.
RootResult FindRootIllinois(
    const std::function<double(double)>& f, double a, double b, double fa, double fb,
    int max_iterations, const std::function<bool(double x, double fx, double a, double b)>& done);

}  // namespace cablessail::engine
