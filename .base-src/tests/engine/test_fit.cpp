#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/fit/polyfit.hpp"
#include "engine/fit/sampling.hpp"

namespace cablessail::engine {
namespace {

TEST(Sampling, ChebyshevNodesFollowEq32) {
  const auto x = ChebyshevNodes(0.0, 85.0, 341);
  ASSERT_EQ(x.size(), 341u);
  for (int k = 1; k <= 341; ++k) {
    const double expected = 42.5 + 42.5 * std::cos((2.0 * k - 1.0) * std::numbers::pi / 682.0);
    EXPECT_DOUBLE_EQ(x[k - 1], expected);
    EXPECT_GT(x[k - 1], 0.0);
    EXPECT_LT(x[k - 1], 85.0);
  }
  // Nodes cluster at the ends: the end gaps are far smaller than the middle gap.
  EXPECT_LT(x[0] - x[1], 0.05 * (x[169] - x[171]));
}

TEST(Sampling, UniformNodesIncludeBothEnds) {
  const auto x = UniformNodes(0.0, 85.0, 341);
  ASSERT_EQ(x.size(), 341u);
  EXPECT_EQ(x.front(), 0.0);
  EXPECT_EQ(x.back(), 85.0);
  EXPECT_NEAR(x[1] - x[0], 0.25, 1e-12);
}

TEST(Sampling, RandomDrawsAreSeededAndInRange) {
  const auto a = UniformRandom(-1.0, 2.0, 500, 42), b = UniformRandom(-1.0, 2.0, 500, 42);
  const auto c = UniformRandom(-1.0, 2.0, 500, 43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  for (double v : a) {
    EXPECT_GE(v, -1.0);
    EXPECT_LT(v, 2.0);
  }
  // Chebyshev-random puts more mass near the ends than uniform: compare the outer 10 %.
  const auto u = UniformRandom(0.0, 1.0, 20000, 7), ch = ChebyshevRandom(0.0, 1.0, 20000, 7);
  const auto outer = [](const std::vector<double>& v) {
    return std::count_if(v.begin(), v.end(), [](double t) { return t < 0.05 || t > 0.95; });
  };
  // Arcsine law: P(outer 10 %) = 1 − (2/π)·asin(0.9) ≈ 0.287 vs 0.10 for uniform.
  EXPECT_NEAR(outer(ch) / 20000.0, 1.0 - 2.0 / std::numbers::pi * std::asin(0.9), 0.01);
  EXPECT_NEAR(outer(u) / 20000.0, 0.10, 0.01);
}

TEST(Sampling, ParsesSpacingNames) {
  Spacing s{};
  for (auto name : {"uniform", "chebyshev", "uniform_random", "chebyshev_random"}) {
    ASSERT_TRUE(ParseSpacing(name, s));
    EXPECT_EQ(SpacingName(s), name);
  }
  EXPECT_FALSE(ParseSpacing("gauss", s));
}

TEST(PolyFit, RecoversKnownPolynomialExactly) {
  const std::vector<double> coefficients = {1.5, -2.0, 0.75, 0.125, -0.03125, 0.004};
  const auto x = ChebyshevNodes(-2.0, 3.0, 60);
  std::vector<double> y;
  for (double v : x) y.push_back(EvaluatePolynomial(coefficients, v));
  FieldErrors errors;
  const auto fit = FitPolynomial(x, y, 5, errors);
  ASSERT_TRUE(fit) << errors[0].message;
  for (size_t j = 0; j < coefficients.size(); ++j) {
    EXPECT_NEAR(fit->coefficients[j], coefficients[j], 1e-9 * std::fabs(coefficients[j]))
        << "coefficient " << j;
  }
  EXPECT_NEAR(fit->r2, 1.0, 1e-14);
  EXPECT_LT(fit->rmse_fit, 1e-12);
}

TEST(PolyFit, RecoversPolynomialOnThesisTensionRange) {
  // x on 0..85 N as in §3.2: the power basis is ill-conditioned there, the scaled QR is not.
  const std::vector<double> coefficients = {0.0, 3.1e-2, -4.0e-4, 2.0e-6};
  const auto x = ChebyshevNodes(0.0, 85.0, 341);
  std::vector<double> y;
  for (double v : x) y.push_back(EvaluatePolynomial(coefficients, v));
  FieldErrors errors;
  const auto fit = FitPolynomial(x, y, 6, errors);
  ASSERT_TRUE(fit);
  for (double v : {0.0, 10.0, 42.5, 85.0}) {
    const double truth = EvaluatePolynomial(coefficients, v);
    EXPECT_NEAR(EvaluatePolynomial(fit->coefficients, v), truth, 1e-9 * (std::fabs(truth) + 1e-3));
  }
  EXPECT_NEAR(fit->coefficients[1], 3.1e-2, 1e-9 * 3.1e-2);
  EXPECT_NEAR(fit->coefficients[4], 0.0, 1e-14);
}

TEST(PolyFit, LinearFitMatchesClosedFormRegression) {
  const std::vector<double> x = {0.3, 1.1, 2.0, 2.9, 4.2, 5.5, 7.1};
  const std::vector<double> y = {1.0, 2.1, 2.8, 4.3, 5.0, 6.6, 7.9};
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i] / x.size();
    my += y[i] / y.size();
  }
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  const double slope = sxy / sxx, intercept = my - slope * mx;
  FieldErrors errors;
  const auto fit = FitPolynomial(x, y, 1, errors);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->coefficients[1], slope, 1e-13);
  EXPECT_NEAR(fit->coefficients[0], intercept, 1e-13);
  EXPECT_NEAR(fit->r2, sxy * sxy / (sxx * syy), 1e-13);  // R² = r² for a line
}

TEST(PolyFit, RungeFunctionUniformVersusChebyshevNodes) {
  // Degree-10 interpolation of 1/(1+25x²) on [-1, 1]: equispaced nodes diverge near the ends
  // (max error ≈ 1.9), Chebyshev nodes stay close (≈ 0.11).
  const auto runge = [](double t) { return 1.0 / (1.0 + 25.0 * t * t); };
  const auto max_error = [&](const std::vector<double>& nodes) {
    std::vector<double> y;
    for (double t : nodes) y.push_back(runge(t));
    FieldErrors errors;
    const auto fit = FitPolynomial(nodes, y, 10, errors);
    EXPECT_TRUE(fit);
    double worst = 0;
    for (double t : UniformNodes(-1.0, 1.0, 2001)) {
      worst = std::max(worst, std::fabs(EvaluatePolynomial(fit->coefficients, t) - runge(t)));
    }
    return worst;
  };
  const double uniform = max_error(UniformNodes(-1.0, 1.0, 11));
  const double chebyshev = max_error(ChebyshevNodes(-1.0, 1.0, 11));
  EXPECT_GT(uniform, 1.5);
  EXPECT_LT(chebyshev, 0.15);
}

TEST(PolyFit, ConstantDataHasUnitR2) {
  FieldErrors errors;
  const auto fit =
      FitPolynomial(std::vector<double>{1, 2, 3}, std::vector<double>{4, 4, 4}, 1, errors);
  ASSERT_TRUE(fit);
  EXPECT_EQ(fit->r2, 1.0);
  EXPECT_NEAR(fit->coefficients[0], 4.0, 1e-14);
}

TEST(PolyFit, RejectsBadDataNamingTheField) {
  FieldErrors errors;
  EXPECT_FALSE(FitPolynomial(std::vector<double>{1, 2, 3}, std::vector<double>{1, 2}, 1, errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/y");

  errors.clear();
  EXPECT_FALSE(
      FitPolynomial(std::vector<double>{1, NAN, 3}, std::vector<double>{1, 2, 3}, 1, errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/x/1");

  errors.clear();
  EXPECT_FALSE(
      FitPolynomial(std::vector<double>{1, 1, 2, 2}, std::vector<double>{1, 2, 3, 4}, 2, errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/x");
  EXPECT_NE(errors[0].message.find("3 distinct"), std::string::npos);

  errors.clear();
  EXPECT_FALSE(FitPolynomial(std::vector<double>{1, 2}, std::vector<double>{1, 2}, 11, errors));
  EXPECT_EQ(errors[0].path, "/order");
}

TEST(PolyFit, ClusteredPointsAreRankDeficient) {
  // Three distinct values, but two closer than double resolution allows after scaling.
  const std::vector<double> x = {0.0, 1.0, 1.0 + 1e-15, 1.0 + 2e-15};
  const std::vector<double> y = {0.0, 1.0, 1.0, 1.0};
  FieldErrors errors;
  EXPECT_FALSE(FitPolynomial(x, y, 3, errors));
  ASSERT_FALSE(errors.empty());
  EXPECT_NE(errors[0].message.find("rank"), std::string::npos);
}

}  // namespace
}  // namespace cablessail::engine
