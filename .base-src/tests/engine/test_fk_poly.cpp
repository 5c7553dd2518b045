#include <gtest/gtest.h>

#include <cmath>

#include "engine/boom/boom.hpp"
#include "engine/fit/polyfit.hpp"
#include "engine/fit/sampling.hpp"
#include "engine/fk/fk_poly.hpp"

namespace cablessail::engine::fk {
namespace {

FkPolySpec SmallSpec() {
  FkPolySpec s;
  s.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  s.points = 41;
  s.nodes = {Spacing::kChebyshev};
  s.orders = {1, 2, 3};
  s.validation_points = 40;
  return s;
}

const FkFit& Find(const FkPolyResult& r, int component, FitAbscissa x, int order) {
  for (const auto& f : r.fits)
    if (f.component == component && f.x == x && f.order == order) return f;
  throw std::runtime_error("fit not found");
}

// Constant curvature geometry: the tendon shortens by r·θ and the tip moves x1 ≈ L·θ/2 for
// small θ, so dx1/dΔl → L / (2 r) = 29 / 0.04 = 725 at the straight boom.
TEST(FkPoly, LinearCoefficientOfX1VsCableChangeIsGeometry) {
  FkPolySpec s = SmallSpec();
  s.tension_to_n = 2.0;  // small deflection: the linear term dominates
  s.components = {0};
  const auto r = RunFkPoly(s);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  const double expected = s.boom.length_m / (2.0 * s.boom.cable_radius_m);
  EXPECT_NEAR(Find(r, 0, FitAbscissa::kCableDisplacement, 3).coefficients[1], expected,
              0.005 * expected);
  EXPECT_NEAR(Find(r, 0, FitAbscissa::kCableDisplacement, 1).coefficients[1], expected,
              0.005 * expected);
  // Over the thesis range (0-85 N) the cubic keeps the same slope at the origin (thesis 726.6).
  s.tension_to_n = 85.0;
  const auto full = RunFkPoly(s);
  EXPECT_NEAR(Find(full, 0, FitAbscissa::kCableDisplacement, 3).coefficients[1], expected,
              0.01 * expected);
}

TEST(FkPoly, FitsImproveWithOrderAndQuaternionStaysUnit) {
  const auto r = RunFkPoly(SmallSpec());
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  EXPECT_EQ(r.solves, 41 + 80);
  EXPECT_EQ(r.fits.size(), 4u * 2u * 3u);
  for (int c : {0, 2, 3, 5}) {
    for (auto x : {FitAbscissa::kTension, FitAbscissa::kCableDisplacement}) {
      EXPECT_LT(Find(r, c, x, 3).rmse_uniform_random, Find(r, c, x, 1).rmse_uniform_random);
      EXPECT_LT(Find(r, c, x, 3).rmse_chebyshev_random, Find(r, c, x, 1).rmse_chebyshev_random);
      EXPECT_GE(Find(r, c, x, 3).r2, Find(r, c, x, 1).r2);
    }
  }
  ASSERT_EQ(r.chosen.size(), 4u);
  EXPECT_TRUE(r.unit_norm.checked);
  EXPECT_TRUE(r.unit_norm.within_tolerance) << r.unit_norm.max_abs_error;
  // The samples themselves are unit quaternions and ascending in tension.
  for (size_t i = 1; i < r.node_samples[0].size(); ++i)
    EXPECT_GT(r.node_samples[0][i].tension_n, r.node_samples[0][i - 1].tension_n);
}

// Thesis Table 3.3 prints qw's cubic coefficient as 3.4242e5; Table 3.6 (Chebyshev) has 3.4157e3.
// Over the Solar Cruiser cable range (0 - 0.0123 m, Table 2.7) only the latter is a unit
// quaternion with qy.
TEST(FkPoly, ThesisTable33FailsTheUnitNormCheckAndTable36Passes) {
  const std::vector<double> qw33 = {1.0, -0.0457, -298.2675, 3.4242e5};
  const std::vector<double> qy33 = {-1.0116e-5, 25.0148, -204.8282, 427.1131};
  const std::vector<double> qw36 = {1.0, -0.0415, -298.4230, 3.4157e3};
  const std::vector<double> qy36 = {-4.3566e-6, 25.0132, -204.7419, 427.7693};
  EXPECT_GT(MaxUnitNormError({qw33, qy33}, 0.0, 0.0123, 1001), 0.1);
  EXPECT_LT(MaxUnitNormError({qw36, qy36}, 0.0, 0.0123, 1001), 1e-3);
}

// Runge's function on 11 nodes: the order-10 interpolant on uniform nodes oscillates near the
// ends; on Chebyshev nodes (Eq 3.2) the maximum error is far smaller.
TEST(FkPoly, ChebyshevNodesTameRungeWhereUniformNodesDoNot) {
  auto runge = [](double x) { return 1.0 / (1.0 + 25.0 * x * x); };
  auto max_error = [&](const std::vector<double>& x) {
    std::vector<double> y;
    for (double v : x) y.push_back(runge(v));
    FieldErrors errors;
    const auto fit = FitPolynomial(x, y, 10, errors);
    EXPECT_TRUE(fit.has_value());
    double worst = 0.0;
    for (double v : UniformNodes(-1.0, 1.0, 2001))
      worst = std::max(worst, std::abs(EvaluatePolynomial(fit->coefficients, v) - runge(v)));
    return worst;
  };
  const double uniform = max_error(UniformNodes(-1.0, 1.0, 11));
  const double chebyshev = max_error(ChebyshevNodes(-1.0, 1.0, 11));
  EXPECT_GT(uniform, 1.5);     // classical value 1.916
  EXPECT_LT(chebyshev, 0.15);  // classical value 0.109
}

TEST(FkPoly, CancelsWhenProgressSaysStop) {
  EXPECT_THROW(RunFkPoly(SmallSpec(), [](double) { return false; }), Cancelled);
}

TEST(FkPoly, ValidatesTheSpec) {
  FkPolySpec s = SmallSpec();
  s.tension_to_n = 0.0;
  s.orders = {1, 1, 11};
  s.points = 5;
  s.components = {9};
  const auto errors = s.Validate();
  std::map<std::string, std::string> by_path;
  for (const auto& e : errors) by_path[e.path] = e.message;
  EXPECT_EQ(by_path["/tension_n/to"], "must be > from");
  EXPECT_EQ(by_path["/orders/1"], "repeats an order");
  EXPECT_EQ(by_path["/orders/2"], "must be in 1..10");
  EXPECT_EQ(by_path["/tension_n/points"], "must be >= 12 (highest order + 1)");
  EXPECT_EQ(by_path["/components/0"], "must be a pose component 0..6");
}

}  // namespace
}  // namespace cablessail::engine::fk
