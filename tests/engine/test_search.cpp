// engine/search on closed-form problems: the boundary of T = c / r, a 2-D optimum with a bound
// and a curved constraint, FORM on linear and 1/x limit states with known beta.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/search/search.hpp"
#include "tests/support/solar_cruiser_closed_form.hpp"

namespace cablessail::engine::search {
namespace {

// One numeric constraint "t(x) <= limit" (null when t > undefined_above) and optionally a
// pass/fail one (holds = t <= undefined_above) in front of it.
struct Model {
  explicit Model(std::function<double(const std::vector<double>&)> t_in, double limit_in = 100.0,
                 double undefined_above_in = 1e300)
      : t(std::move(t_in)), limit(limit_in), undefined_above(undefined_above_in) {}
  std::function<double(const std::vector<double>&)> t;
  double limit = 100.0;
  double undefined_above = 1e300;
  bool pass_fail_only = false;
  std::function<double(const std::vector<double>&)> objective;
  int calls = 0;

  Evaluation operator()(const std::vector<double>& x) {
    ++calls;
    const double v = t(x);
    Evaluation e;
    const bool defined = v <= undefined_above;
    if (pass_fail_only) {
      e.margins = {std::nullopt};
      e.values = {std::nullopt};
      e.holds = {v <= limit};
    } else {
      e.margins = {defined ? std::optional<double>((limit - v) / std::abs(limit)) : std::nullopt};
      e.values = {defined ? std::optional<double>(v) : std::nullopt};
      e.holds = {defined && v <= limit};
    }
    e.feasible = e.holds[0];
    if (objective) e.objective = objective(x);
    return e;
  }

  BatchEvaluator Batch() {
    return [this](const std::vector<std::vector<double>>& xs) {
      std::vector<Evaluation> out;
      for (const auto& x : xs) out.push_back((*this)(x));
      return out;
    };
  }
};

constexpr double kC = testing::kScTensionTimesRadiusNm;  // T = kC / r (Solar Cruiser)

std::vector<Variable> Radius() { return {{"r", 0.005, 0.05, false, std::nullopt, std::nullopt}}; }

TEST(FindBoundary, BrentOnTheMarginFindsTheSmallestFeasibleRadius) {
  Model m([](const std::vector<double>& x) { return kC / x[0]; });
  Options o;
  o.tolerance = 1e-6;
  int n = 0;
  const auto r = FindBoundary(m.Batch(), Radius(), {0.02}, 0, true, o, n);
  EXPECT_TRUE(r.found);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.method, "brent");
  EXPECT_NEAR(r.x[0], kC / 100, 1e-6 * kC / 100);
  EXPECT_GE(r.x[0], kC / 100);  // the feasible side
  EXPECT_LE(n, 12);
  EXPECT_EQ(n, m.calls);
}

TEST(FindBoundary, SecantFromTheFeasibleSideWhenTheMarginIsUndefinedBeyondTheFlip) {
  Model m([](const std::vector<double>& x) { return kC / x[0]; }, 100.0, 100.0);
  Options o;
  o.tolerance = 1e-6;
  int n = 0;
  const auto r = FindBoundary(m.Batch(), Radius(), {0.02}, 0, true, o, n);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], kC / 100, 1e-6 * kC / 100);
  EXPECT_LE(n, 20);
}

TEST(FindBoundary, BisectionOnAPassFailFlipInParallelBatches) {
  Model m([](const std::vector<double>& x) { return kC / x[0]; });
  m.pass_fail_only = true;
  Options o;
  o.tolerance = 1e-4;
  for (int parallel : {1, 2, 4}) {
    o.parallel = parallel;
    int n = 0;
    const auto r = FindBoundary(m.Batch(), Radius(), {0.02}, 0, true, o, n);
    EXPECT_TRUE(r.converged) << parallel;
    EXPECT_EQ(r.method, "bisection");
    EXPECT_NEAR(r.x[0], kC / 100, 1e-4 * kC / 100) << parallel;
    EXPECT_GE(r.x[0], kC / 100);
    EXPECT_LE(r.tolerance_reached, 1e-4);
    EXPECT_LE(n, parallel == 1 ? 20 : 40) << parallel;
  }
}

TEST(FindBoundary, LargestFeasibleBoundsAndNothingFeasible) {
  // Feasible below the flip: the largest r with r <= 0.03.
  Model below([](const std::vector<double>& x) { return x[0]; }, 0.03);
  Options o;
  int n = 0;
  auto r = FindBoundary(below.Batch(), Radius(), {0.02}, 0, false, o, n);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.x[0], 0.03, 1e-5 * 0.03);
  EXPECT_LE(r.x[0], 0.03);
  // Feasible everywhere: the bound.
  Model all([](const std::vector<double>&) { return 1.0; });
  r = FindBoundary(all.Batch(), Radius(), {0.02}, 0, true, o, n = 0);
  EXPECT_EQ(r.method, "bound");
  EXPECT_EQ(r.x[0], 0.005);
  EXPECT_EQ(n, 2);
  // Feasible nowhere: not found, the least infeasible point given.
  Model none([](const std::vector<double>& x) { return 1000.0 + x[0]; });
  r = FindBoundary(none.Batch(), Radius(), {0.02}, 0, true, o, n = 0);
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.x[0], 0.005);
}

TEST(FindBoundary, IntegerVariableStopsAtAdjacentIntegers) {
  Model m([](const std::vector<double>& x) { return 7.3 / x[0]; }, 1.0);  // feasible from 8
  std::vector<Variable> v{{"n", 1, 100, true, std::nullopt, std::nullopt}};
  Options o;
  int n = 0;
  const auto r = FindBoundary(m.Batch(), v, {10}, 0, true, o, n);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.x[0], 8.0);
  EXPECT_EQ(r.other_side[0], 7.0);
}

TEST(Optimize, CobylaFindsACurvedConstraintAgainstABound) {
  // min L over (L, r) in [20, 80] x [0.01, 0.04] with T = a / (r L) <= 80: the radius bound and
  // the tension bind, L* = a / (80 * 0.04); undefined (null) above 100 N.
  const double a = 80.0 * 0.04 * 47.5;
  Model m([&](const std::vector<double>& x) { return a / (x[1] * x[0]); }, 80.0, 100.0);
  m.objective = [](const std::vector<double>& x) { return x[0]; };
  std::vector<Variable> v{{"L", 20, 80, false, std::nullopt, std::nullopt},
                          {"r", 0.01, 0.04, false, std::nullopt, std::nullopt}};
  Options o;
  o.tolerance = 1e-5;
  o.max_evaluations = 150;
  int n = 0;
  const auto r = Optimize(m.Batch(), v, o, n);
  EXPECT_TRUE(r.found);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.x[0], 47.5, 0.02);
  EXPECT_NEAR(r.x[1], 0.04, 1e-6);
  EXPECT_LE(n, 150);
  const auto s = Sensitivities(m.Batch(), v, r.x, r.at, n);
  EXPECT_NEAR(*s.objective[0], 1.0, 1e-9);
  EXPECT_NEAR(*s.objective[1], 0.0, 1e-12);
  EXPECT_NEAR(*s.values[0][0], -a / (r.x[1] * r.x[0] * r.x[0]), 1e-3);
}

TEST(Optimize, NoFeasiblePointGivesTheLeastInfeasible) {
  Model m([](const std::vector<double>& x) { return 200.0 - x[0]; }, 80.0, 1e300);
  m.objective = [](const std::vector<double>& x) { return x[0]; };
  std::vector<Variable> v{{"a", 0, 100, false, std::nullopt, std::nullopt},
                          {"b", 0, 1, false, std::nullopt, std::nullopt}};
  Options o;
  o.max_evaluations = 60;
  int n = 0;
  const auto r = Optimize(m.Batch(), v, o, n);
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.converged);
  EXPECT_NEAR(r.x[0], 100.0, 1e-6);
}

TEST(Form, LinearLimitStateOfTwoNormals) {
  // g = (b - x1 - x2) / b: beta = (b - mu1 - mu2) / sqrt(s1^2 + s2^2), alpha_i^2 = s_i^2 / sum.
  Model m([](const std::vector<double>& x) { return x[0] + x[1]; }, 10.0);
  Distribution d1{Distribution::Kind::kNormal, 3.0, 1.0}, d2{Distribution::Kind::kNormal, 4.0, 2.0};
  std::vector<Variable> v{{"x1", 0, 0, false, std::nullopt, d1},
                          {"x2", 0, 0, false, std::nullopt, d2}};
  Options o;
  int n = 0;
  const auto r = RunForm(m.Batch(), v, o, n);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_NEAR(r.beta, 3.0 / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(r.probability_of_failure, NormalCdf(-3.0 / std::sqrt(5.0)), 1e-9);
  EXPECT_NEAR(r.importance[0], 0.2, 1e-4);
  EXPECT_NEAR(r.importance[1], 0.8, 1e-4);
  EXPECT_NEAR(r.x[0] + r.x[1], 10.0, 1e-5);
}

TEST(Form, OneOverRadiusAsTheSolarCruiserTarget) {
  // T = kC / r > 95 fails, r ~ N(0.02, 0.002): beta = (0.02 - kC / 95) / 0.002.
  Model m([](const std::vector<double>& x) { return kC / x[0]; }, 95.0, 200.0);
  std::vector<Variable> v{
      {"r", 0, 0, false, std::nullopt, Distribution{Distribution::Kind::kNormal, 0.02, 0.002}}};
  Options o;
  int n = 0;
  const auto r = RunForm(m.Batch(), v, o, n);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.beta, (0.02 - kC / 95) / 0.002, 1e-6);
  EXPECT_NEAR(r.x[0], kC / 95, 1e-9);
  EXPECT_NEAR(r.importance[0], 1.0, 1e-12);
  EXPECT_LE(n, 20);
}

TEST(Form, LognormalAndAFailingMedianGiveTheSignedBeta) {
  // x lognormal with mean 1, sd 0.3; g = (x - c) / c, failure x < c: beta = (m - ln c) / s.
  Distribution d{Distribution::Kind::kLognormal, 1.0, 0.3};
  const double s = std::sqrt(std::log1p(0.09)), mu = -s * s / 2;
  for (double c : {0.6, 1.3}) {
    Model m([](const std::vector<double>& x) { return -x[0]; }, -c);
    std::vector<Variable> v{{"x", 0, 0, false, std::nullopt, d}};
    Options o;
    int n = 0;
    const auto r = RunForm(m.Batch(), v, o, n);
    EXPECT_TRUE(r.converged) << c;
    EXPECT_NEAR(r.beta, (mu - std::log(c)) / s, 1e-6) << c;
  }
}

TEST(Form, Transformations) {
  EXPECT_NEAR(NormalCdf(-1.6448536269514722), 0.05, 1e-12);
  Distribution u{Distribution::Kind::kUniform, 0, 0, 2.0, 6.0};
  EXPECT_NEAR(FromStandardNormal(u, 0.0), 4.0, 1e-12);
  EXPECT_NEAR(FromStandardNormal(u, -1.6448536269514722), 2.2, 1e-9);
  Distribution t{Distribution::Kind::kTruncatedNormal, 1.0, 1.0, 0.0, 5.0};
  EXPECT_GT(FromStandardNormal(t, -40.0), -1e-12);
  EXPECT_LT(FromStandardNormal(t, 40.0), 5.0 + 1e-12);
  Distribution sym{Distribution::Kind::kTruncatedNormal, 1.0, 1.0, -1.0, 3.0};
  EXPECT_NEAR(FromStandardNormal(sym, 0.0), 1.0, 1e-12);
}

}  // namespace
}  // namespace cablessail::engine::search
