// Root finders of engine/common/roots.hpp on problems with known answers: Brent's method and
// Illinois false position on cos x = x and on Wallis' cubic x^3 - 2x - 5 = 0, behaviour at the
// tolerance, the bracket ends, a non-bracketing interval, non-finite values and the iteration cap.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/common/roots.hpp"

using cablessail::engine::FindRootBrent;
using cablessail::engine::FindRootIllinois;
using cablessail::engine::RootResult;

namespace {

// The Dottie number, the fixed point of cos (OEIS A003957).
constexpr double kDottie = 0.739085133215160641655312087673873404;
// The real root of x^3 - 2x - 5 (Wallis 1685; Newton's and Brent's own test problem).
constexpr double kWallis = 2.094551481542326591482386540579302963;

double CosMinusX(double x) { return std::cos(x) - x; }
double Wallis(double x) { return x * x * x - 2.0 * x - 5.0; }

RootResult Brent(double (*f)(double), double a, double b, double tol, int max_eval = 100) {
  return FindRootBrent(f, a, b, f(a), f(b), tol, max_eval);
}

// Illinois with a stopping test on the bracket width.
RootResult Illinois(double (*f)(double), double a, double b, double width, int max_it = 100) {
  return FindRootIllinois(f, a, b, f(a), f(b), max_it,
                          [&](double, double, double lo, double hi) { return hi - lo <= width; });
}

TEST(Brent, FindsTheDottieNumber) {
  const auto r = Brent(CosMinusX, 0.0, 1.0, 1e-14);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, kDottie, 1e-14);
  EXPECT_NEAR(r.fx, CosMinusX(r.x), 0.0);
  EXPECT_LT(std::abs(r.fx), 1e-13);
  // Superlinear: bisection would need log2(1 / 1e-14) = 47 evaluations.
  EXPECT_LE(r.evaluations, 10);
  EXPECT_GE(r.evaluations, 3);
}

TEST(Brent, FindsWallisRootFromEitherOrientation) {
  const auto r = Brent(Wallis, 2.0, 3.0, 1e-13);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, kWallis, 1e-13);
  // The bracket may be given with f(a) > 0 > f(b) (a > b works too: only the signs matter).
  const auto s = Brent(Wallis, 3.0, 2.0, 1e-13);
  ASSERT_TRUE(s.converged) << s.message;
  EXPECT_NEAR(s.x, kWallis, 1e-13);
  EXPECT_LE(r.evaluations, 12);
}

TEST(Brent, StopsAtTheToleranceAndNoFurther) {
  // The error is within the tolerance asked for, at each of several tolerances, and a loose
  // tolerance costs fewer evaluations than a tight one.
  int previous = 0;
  for (double tol : {1e-2, 1e-5, 1e-8, 1e-12}) {
    const auto r = Brent(CosMinusX, 0.0, 1.0, tol);
    ASSERT_TRUE(r.converged) << tol;
    EXPECT_LE(std::abs(r.x - kDottie), tol) << tol;
    EXPECT_GE(r.evaluations, previous) << tol;
    previous = r.evaluations;
  }
  EXPECT_GT(previous, Brent(CosMinusX, 0.0, 1.0, 1e-2).evaluations);
  // A tolerance wider than the bracket: no evaluation at all, the better end is returned.
  const auto wide = Brent(CosMinusX, 0.7, 0.8, 1.0);
  EXPECT_TRUE(wide.converged);
  EXPECT_EQ(wide.evaluations, 0);
  EXPECT_TRUE(wide.x == 0.7 || wide.x == 0.8);
}

TEST(Brent, FallsBackToBisectionOnAStepAndStillMeetsTheTolerance) {
  // A sign step at 1/3: interpolation is useless, the safeguard bisects; the answer is still within
  // the tolerance of the jump, at about the cost of bisection (log2(1 / tol) evaluations).
  const double jump = 1.0 / 3.0;
  auto step = [&](double x) { return x < jump ? -1.0 : 1.0; };
  for (double tol : {1e-3, 1e-6, 1e-9}) {
    const auto r = FindRootBrent(step, 0.0, 1.0, -1.0, 1.0, tol);
    ASSERT_TRUE(r.converged) << tol;
    EXPECT_LE(std::abs(r.x - jump), tol) << tol;
    EXPECT_LE(r.evaluations, 2 * std::ceil(std::log2(1.0 / tol))) << tol;
  }
}

TEST(Brent, RootAtABracketEndCostsNothing) {
  const auto r = FindRootBrent([](double x) { return x - 1.0; }, 1.0, 4.0, 0.0, 3.0, 1e-12);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.x, 1.0);
  EXPECT_EQ(r.fx, 0.0);
  EXPECT_EQ(r.evaluations, 0);
  const auto s = FindRootBrent([](double x) { return x - 4.0; }, 1.0, 4.0, -3.0, 0.0, 1e-12);
  EXPECT_TRUE(s.converged);
  EXPECT_EQ(s.x, 4.0);
}

TEST(Brent, ReportsANonBracketingIntervalAsFailure) {
  // cos x - x > 0 on [0, 0.5]: no sign change.
  const auto r = Brent(CosMinusX, 0.0, 0.5, 1e-12);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_NE(r.message.find("not bracketed"), std::string::npos) << r.message;
  EXPECT_EQ(r.x, 0.5);  // the end with the smaller |f|
  EXPECT_EQ(r.fx, CosMinusX(0.5));
  // x^2 + 1 has no real root at all.
  const auto q = FindRootBrent([](double x) { return x * x + 1.0; }, -1.0, 1.0, 2.0, 2.0, 1e-9);
  EXPECT_FALSE(q.converged);
  // A non-finite bracket value is not a bracket either.
  const double inf = std::numeric_limits<double>::infinity();
  const auto n = FindRootBrent(CosMinusX, 0.0, 1.0, inf, CosMinusX(1.0), 1e-9);
  EXPECT_FALSE(n.converged);
}

TEST(Brent, HonoursTheEvaluationCap) {
  const auto r = Brent(CosMinusX, 0.0, 1.0, 1e-15, 2);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.evaluations, 2);
  EXPECT_NE(r.message.find("did not converge within 2 evaluations"), std::string::npos)
      << r.message;
  // Still an estimate inside the original bracket.
  EXPECT_GE(r.x, 0.0);
  EXPECT_LE(r.x, 1.0);
  const auto none = Brent(CosMinusX, 0.0, 1.0, 1e-15, 0);
  EXPECT_FALSE(none.converged);
  EXPECT_EQ(none.evaluations, 0);
}

TEST(Brent, StopsOnANonFiniteValueAndLetsExceptionsThrough) {
  // f = 1 - 1.1 x, but NaN right of 0.5: the first (secant) step from the bracket [0, 1] lands at
  // 1 / 1.1 = 0.909, where f is NaN. The solver stops there and returns the last finite point.
  int calls = 0;
  const auto r = FindRootBrent(
      [&](double x) {
        ++calls;
        return x > 0.5 ? std::nan("") : 1.0 - 1.1 * x;
      },
      0.0, 1.0, 1.0, -0.1, 1e-12);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
  EXPECT_EQ(r.x, 1.0);
  EXPECT_EQ(r.fx, -0.1);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(calls, 1);
  EXPECT_THROW(FindRootBrent([](double) -> double { throw std::runtime_error("stop"); }, 0.0, 1.0,
                             1.0, -1.0, 1e-9),
               std::runtime_error);
}

TEST(Illinois, FindsTheDottieNumberAndWallisRoot) {
  // Stopping on the bracket width: both ends must move, which the halving of the retained end's
  // value makes happen (plain regula falsi would keep one end for good).
  const auto r = Illinois(CosMinusX, 0.0, 1.0, 1e-10);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, kDottie, 1e-10);
  EXPECT_EQ(r.fx, CosMinusX(r.x));
  EXPECT_LE(r.evaluations, 15);
  const auto w = Illinois(Wallis, 2.0, 3.0, 1e-10);
  ASSERT_TRUE(w.converged) << w.message;
  EXPECT_NEAR(w.x, kWallis, 1e-10);
  EXPECT_LE(w.evaluations, 20);
}

TEST(Illinois, BeatsPlainFalsePositionOnAConvexFunction) {
  // x^10 - 1 on [0, 1.5]: plain regula falsi keeps the right end and creeps in from the left
  // (283 evaluations to 1e-10); the Illinois halving gets there superlinearly (16).
  const auto r = FindRootIllinois(
      [](double x) { return std::pow(x, 10) - 1.0; }, 0.0, 1.5, -1.0, std::pow(1.5, 10) - 1.0, 200,
      [](double x, double, double, double) { return std::abs(x - 1.0) < 1e-10; });
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x, 1.0, 1e-10);
  EXPECT_LE(r.evaluations, 25);
}

TEST(Illinois, PassesTheBracketToTheStoppingTest) {
  // Every bracket the test sees contains the root and shrinks.
  double last_width = 1.0;
  bool nested = true;
  const auto r = FindRootIllinois(CosMinusX, 0.0, 1.0, CosMinusX(0.0), CosMinusX(1.0), 100,
                                  [&](double x, double fx, double a, double b) {
                                    nested = nested && a <= kDottie && kDottie <= b &&
                                             b - a <= last_width && a <= x && x <= b &&
                                             fx == CosMinusX(x);
                                    last_width = b - a;
                                    return std::abs(fx) < 1e-15;
                                  });
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(nested);
}

TEST(Illinois, HonoursTheIterationCap) {
  const auto r = Illinois(CosMinusX, 0.0, 1.0, 0.0, 3);  // a zero width is never reached
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_NE(r.message.find("did not converge within 3"), std::string::npos) << r.message;
  // No iteration at all: the last point is b with its value.
  const auto none = Illinois(CosMinusX, 0.0, 1.0, 0.0, 0);
  EXPECT_FALSE(none.converged);
  EXPECT_EQ(none.evaluations, 0);
  EXPECT_EQ(none.x, 1.0);
  EXPECT_EQ(none.fx, CosMinusX(1.0));
}

}  // namespace
