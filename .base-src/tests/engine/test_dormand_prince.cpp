// The Dormand-Prince 5(4) step of engine/common/dormand_prince.hpp on problems with known answers:
// y' = -y (exp(-t)), the harmonic oscillator (energy and phase), the observed order of the
// solution and of the error estimate, the error norm's scaling and its uncontrolled states, and
// step rejection on a stiff-ish transient under a textbook step-size controller.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "engine/common/dormand_prince.hpp"

using cablessail::engine::DormandPrince54;

namespace {

template <std::size_t N>
using State = std::array<double, N>;

struct Run {
  double t = 0.0;
  long accepted = 0, rejected = 0, evaluations = 0;
};

// A plain adaptive driver (Hairer, Norsett, Wanner I, II.4: safety 0.9, factor limits 0.2 and 5,
// exponent 1/5) that lands exactly on t_end; the stepper itself owns no step control.
template <std::size_t N, typename Rhs>
Run Integrate(const Rhs& rhs, State<N>& y, double t_end, double rtol, double atol,
              double h0 = 1e-3) {
  DormandPrince54<N> dp(rtol, atol);
  Run run;
  auto counted = [&](const State<N>& x, State<N>& dx) {
    ++run.evaluations;
    rhs(run.t, x, dx);
  };
  State<N> k1, k7, y1;
  counted(y, k1);
  double h = h0;
  while (run.t < t_end) {
    if (run.accepted + run.rejected >= 1'000'000 || !(h > 1e-14)) {
      ADD_FAILURE() << "no progress at t = " << run.t << " (h = " << h << ")";
      break;
    }
    const bool last = run.t + h >= t_end;
    const double hs = last ? t_end - run.t : h;
    // The driver's rhs sees the stage times through run.t only for autonomous problems; the
    // non-autonomous one below carries t as a state.
    const double err = dp.Step(counted, y, k1, hs, y1, k7);
    const double fac = std::clamp(0.9 * std::pow(std::max(err, 1e-10), -0.2), 0.2, 5.0);
    if (!(err <= 1.0)) {
      ++run.rejected;
      h = hs * std::min(1.0, fac);
      continue;
    }
    ++run.accepted;
    run.t = last ? t_end : run.t + hs;
    y = y1;
    k1 = k7;
    h = hs * fac;
  }
  return run;
}

// Fixed steps of size t_end / n.
template <std::size_t N, typename Rhs>
void FixedSteps(const Rhs& rhs, State<N>& y, double t_end, int n, double* max_err = nullptr) {
  DormandPrince54<N> dp(1.0, 1.0);
  State<N> k1, k7, y1;
  rhs(y, k1);
  const double h = t_end / n;
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    worst = std::max(worst, dp.Step(rhs, y, k1, h, y1, k7));
    y = y1;
    k1 = k7;
  }
  if (max_err) *max_err = worst;
}

const auto kDecay = [](double, const State<1>& y, State<1>& dy) { dy[0] = -y[0]; };
const auto kDecayFixed = [](const State<1>& y, State<1>& dy) { dy[0] = -y[0]; };
// x'' = -x as (x, v); starts at (1, 0): x = cos t, v = -sin t, energy (x^2 + v^2) / 2 = 1/2.
const auto kOscillator = [](const State<2>& y, State<2>& dy) {
  dy[0] = y[1];
  dy[1] = -y[0];
};

TEST(DormandPrince, DecayMatchesExpMinusT) {
  for (double tol : {1e-6, 1e-9, 1e-12}) {
    State<1> y{1.0};
    const auto run = Integrate<1>(kDecay, y, 5.0, tol, tol * 1e-3);
    EXPECT_NEAR(y[0], std::exp(-5.0), 20 * tol * std::exp(-5.0) + 1e-14) << tol;
    EXPECT_GT(run.accepted, 0);
    // FSAL: six new evaluations per step attempt, one for the start.
    EXPECT_EQ(run.evaluations, 1 + 6 * (run.accepted + run.rejected));
  }
}

TEST(DormandPrince, OneStepOfDecayIsTheMethodsStabilityPolynomial) {
  // For y' = -y, one step is y0 R(-h), R the method's stability polynomial
  // 1 + z + z^2/2 + z^3/6 + z^4/24 + z^5/120 + z^6/600 (Hairer, Norsett, Wanner I, II.5), which
  // agrees with exp(-h) through h^5 (order 5): the local error R(-h) - exp(-h) is
  // (1/600 - 1/720) h^6 + h^7 / 5040 - h^8 / 40320 + ...
  DormandPrince54<1> dp(1e-6, 1e-6);
  double previous = 0.0;
  for (double h : {0.4, 0.2, 0.1, 0.05}) {
    State<1> y{1.0}, k1{-1.0}, y1, k7;
    dp.Step(kDecayFixed, y, k1, h, y1, k7);
    const double z = -h;
    const double r = 1 + z + z * z / 2 + std::pow(z, 3) / 6 + std::pow(z, 4) / 24 +
                     std::pow(z, 5) / 120 + std::pow(z, 6) / 600;
    EXPECT_NEAR(y1[0], r, 4e-16) << h;
    const double local = y1[0] - std::exp(-h);
    EXPECT_NEAR(local / std::pow(h, 6), 1.0 / 3600.0 + h / 5040.0 - h * h / 40320.0, 1e-3 / 3600.0)
        << h;
    if (previous > 0.0) {
      EXPECT_NEAR(std::log2(previous / local), 6.0, 0.3) << h;
    }
    previous = local;
    EXPECT_EQ(k7[0], -y1[0]);  // FSAL: k7 = f(y1)
  }
}

TEST(DormandPrince, HarmonicOscillatorKeepsEnergyAndPhase) {
  State<2> y{1.0, 0.0};
  const double t_end = 10.0 * 2.0 * std::numbers::pi;  // ten periods
  const auto run = Integrate<2>([](double, const State<2>& s, State<2>& d) { kOscillator(s, d); },
                                y, t_end, 1e-10, 1e-12);
  // Back at (1, 0): position and velocity to the tolerance (the phase error shows in v).
  EXPECT_NEAR(y[0], 1.0, 1e-8);
  EXPECT_NEAR(y[1], 0.0, 1e-8);
  const double phase = std::atan2(-y[1], y[0]);  // x = cos(t + phase) in exact arithmetic 0
  EXPECT_NEAR(phase, 0.0, 1e-8);
  EXPECT_NEAR(0.5 * (y[0] * y[0] + y[1] * y[1]), 0.5, 1e-8);
  // A smooth problem: rejections only while the first (small) step grows 5x at a time.
  EXPECT_LT(run.rejected, run.accepted / 4);
}

TEST(DormandPrince, ObservedOrderWithFixedStepsIsFive) {
  // Global error at t = 2 pi for n and 2n steps: ratio 2^5 = 32.
  auto error = [](int n) {
    State<2> y{1.0, 0.0};
    FixedSteps<2>(kOscillator, y, 2.0 * std::numbers::pi, n);
    return std::hypot(y[0] - 1.0, y[1]);
  };
  const double e20 = error(20), e40 = error(40), e80 = error(80);
  EXPECT_NEAR(std::log2(e20 / e40), 5.0, 0.25);
  EXPECT_NEAR(std::log2(e40 / e80), 5.0, 0.25);
  EXPECT_LT(e80, 1e-8);
}

TEST(DormandPrince, ErrorEstimateScalesAsHToTheFifth) {
  // The embedded estimate |y5 - y4| is the 4th-order solution's local error: O(h^5). With
  // rtol = 0 and atol = 1 the returned norm is the estimate itself.
  DormandPrince54<2> dp(0.0, 1.0);
  double previous = 0.0;
  for (double h : {0.4, 0.2, 0.1}) {
    State<2> y{1.0, 0.0}, k1{0.0, -1.0}, y1, k7;
    const double est = dp.Step(kOscillator, y, k1, h, y1, k7);
    EXPECT_GT(est, 0.0);
    if (previous > 0.0) {
      EXPECT_NEAR(std::log2(previous / est), 5.0, 0.3) << h;
    }
    previous = est;
  }
}

TEST(DormandPrince, AdaptiveErrorFollowsTheTolerance) {
  // Tolerance 100x smaller: global error between 10x and 1000x smaller, and more steps (the step
  // size scales as tol^(1/5): 100^(1/5) = 2.5x the steps).
  double previous_err = 0.0;
  long previous_steps = 0;
  for (double tol : {1e-5, 1e-7, 1e-9, 1e-11}) {
    State<2> y{1.0, 0.0};
    const auto run = Integrate<2>([](double, const State<2>& s, State<2>& d) { kOscillator(s, d); },
                                  y, 2.0 * std::numbers::pi, tol, tol);
    const double err = std::hypot(y[0] - 1.0, y[1]);
    EXPECT_LT(err, 100 * tol) << tol;
    if (previous_err > 0.0) {
      EXPECT_GT(previous_err / err, 10.0) << tol;
      EXPECT_LT(previous_err / err, 1000.0) << tol;
      EXPECT_NEAR(static_cast<double>(run.accepted) / previous_steps, 2.5, 0.8) << tol;
    }
    previous_err = err;
    previous_steps = run.accepted;
  }
}

TEST(DormandPrince, ErrorNormIsScaledAndIgnoresUncontrolledStates) {
  // y' = 1 (exact for any Runge-Kutta method: zero error) and z' = z (controlled or not).
  auto rhs = [](const State<2>& s, State<2>& d) {
    d[0] = 1.0;
    d[1] = s[1];
  };
  State<2> y{0.0, 1.0}, k1{1.0, 1.0}, y1, k7;
  DormandPrince54<2> only_first(1e-12, 1e-12, 1);
  EXPECT_LT(only_first.Step(rhs, y, k1, 0.5, y1, k7), 1e-3);  // rounding only
  EXPECT_NEAR(y1[0], 0.5, 1e-15);
  EXPECT_NEAR(y1[1], std::exp(0.5), 1e-5);  // still integrated
  DormandPrince54<2> both(1e-12, 1e-12);
  const double e_both = both.Step(rhs, y, k1, 0.5, y1, k7);
  EXPECT_GT(e_both, 1.0);
  // Scaling: a 10x looser absolute tolerance (rtol 0) gives a 10x smaller norm.
  DormandPrince54<2> abs1(0.0, 1e-8), abs10(0.0, 1e-7);
  const double n1 = abs1.Step(rhs, y, k1, 0.5, y1, k7), n10 = abs10.Step(rhs, y, k1, 0.5, y1, k7);
  EXPECT_NEAR(n1 / n10, 10.0, 1e-9);
  // The relative part scales by the larger of |y0| and |y1|: z grows from 1 to e^0.5 here, so a
  // purely relative norm is the absolute one over y1.
  DormandPrince54<2> rel(1.0, 0.0, 2), abs(0.0, 1.0, 2);
  const double nr = rel.Step(rhs, y, k1, 0.5, y1, k7), na = abs.Step(rhs, y, k1, 0.5, y1, k7);
  EXPECT_NEAR(na / nr, y1[1], 1e-12);
}

TEST(DormandPrince, RejectsStepsOnAStiffishTransient) {
  // y' = -1000 (y - cos t): the solution follows cos t closely, and from y(0) = 2 a transient
  // exp(-1000 t) dies in ~5 ms. A first step of 0.1 s is far too long: rejected until
  // h ~ 1e-3, then the controller grows it on the slow solution (stability, not accuracy, caps
  // it near 3.3 / 1000 after the transient, hence further rejections).
  constexpr double kLambda = 1000.0;
  // t carried as a state so the stages see their own times: s = (y, t).
  auto rhs = [](double, const State<2>& s, State<2>& d) {
    d[0] = -kLambda * (s[0] - std::cos(s[1]));
    d[1] = 1.0;
  };
  State<2> s{2.0, 0.0};
  const auto run = Integrate<2>(rhs, s, 0.2, 1e-8, 1e-10, 0.1);
  EXPECT_GT(run.rejected, 0);
  // Exact: y = A cos t + B sin t + C exp(-lambda t), A = l^2 / (l^2 + 1), B = l / (l^2 + 1),
  // C = 2 - A.
  const double l2 = kLambda * kLambda, a = l2 / (l2 + 1), b = kLambda / (l2 + 1), c = 2.0 - a;
  const double t = 0.2;
  EXPECT_NEAR(s[1], t, 1e-15);
  EXPECT_NEAR(s[0], a * std::cos(t) + b * std::sin(t) + c * std::exp(-kLambda * t), 1e-7);
  // A non-stiff solver pays for stiffness: hundreds of steps for 0.2 s of a slow cosine.
  EXPECT_GT(run.accepted, 50);
}

}  // namespace
