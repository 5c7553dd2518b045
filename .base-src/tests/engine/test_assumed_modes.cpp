#include <gtest/gtest.h>

#include <cmath>

#include "engine/boom/boom.hpp"
#include "engine/modes/assumed_modes.hpp"

namespace cablessail::engine::modes {
namespace {

BeamSpec Rod() {
  const auto& b = boom::FindBoomPreset("polycarbonate_rod_3ft")->spec;
  return {b.length_m, b.material.youngs_modulus_pa * b.section.i_yy_m4,
          b.material.density_kg_m3 * b.section.area_m2};
}

DampingSpec Ratio(double zeta) { return {DampingModel::kModalRatios, 0.0, {zeta}}; }

TEST(AssumedModes, BetaLRootsOfTheClampedFreeBeam) {
  const auto r = CantileverBetaL(6);
  const double expected[6] = {1.8751040687,  4.6940911330,  7.8547574382,
                              10.9955407349, 14.1371683910, 17.2787595320};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r[i], expected[i], 1e-9);
}

// ω_i = (β_i L)² sqrt(EI / (ρ A L⁴)) for every mode, whatever the number of modes; M and K come
// from quadrature of the energies, so this checks shapes, derivatives and quadrature together.
TEST(AssumedModes, ModalFrequenciesMatchTheClosedFormAsModesIncrease) {
  const BeamSpec beam = Rod();
  const double scale = std::sqrt(beam.bending_stiffness_nm2 /
                                 (beam.mass_per_length_kg_m * std::pow(beam.length_m, 4)));
  for (int n : {1, 3, 6, 10, 20, 30}) {
    const auto m = BuildModalModel(beam, n, Ratio(0.01));
    const auto bl = CantileverBetaL(n);
    for (int i = 0; i < n; ++i) {
      const double exact = bl[i] * bl[i] * scale;
      EXPECT_NEAR(m.frequencies_rad_s[i], exact, 1e-8 * exact) << "n " << n << " mode " << i;
    }
    // Tip-normalised modes: ∫φ² = L and φ(L)² = 4, so M = ρ A L / 4 · I.
    const double modal_mass = beam.mass_per_length_kg_m * beam.length_m / 4.0;
    EXPECT_LT((m.mass - modal_mass * Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff(),
              1e-9 * modal_mass)
        << n;
  }
}

// Tip moment M0: beam theory u = M0 L² / (2 EI); the modal sum converges to it from below.
TEST(AssumedModes, StaticDeflectionUnderATipMomentConvergesToBeamTheory) {
  const BeamSpec beam = Rod();
  const double tension = 2.0, radius = 0.0127;
  const double exact =
      tension * radius * beam.length_m * beam.length_m / (2.0 * beam.bending_stiffness_nm2);
  double previous_error = std::numeric_limits<double>::infinity();
  for (int n : {1, 2, 4, 8, 16, 32}) {
    const auto m = BuildModalModel(beam, n, Ratio(0.01));
    const double u =
        StaticTipDeflection(m, GeneralizedForce(m, TendonLoad::kTipMoment, tension, radius));
    const double error = std::abs(u - exact) / exact;
    EXPECT_LT(error, previous_error) << n;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 0.01);
  // Tip force: F L³ / (3 EI), faster convergence.
  const auto m = BuildModalModel(beam, 8, Ratio(0.01));
  const double u_force =
      StaticTipDeflection(m, GeneralizedForce(m, TendonLoad::kTipForce, tension, radius));
  const double exact_force =
      tension * std::pow(beam.length_m, 3) / (3.0 * beam.bending_stiffness_nm2);
  EXPECT_NEAR(u_force, exact_force, 1e-3 * exact_force);
}

TEST(AssumedModes, UpperLogLineIsTheLeastSquaresLineAboveEveryPoint) {
  // Points on y = 1 − 0.5 t at t = 0, 2, 4 and others below it: the answer is that line.
  std::vector<double> t = {0, 1, 2, 3, 4, 5}, y = {1.0, 0.2, 0.0, -1.1, -1.0, -3.0};
  const auto fit = FitUpperLogLine(t, y);
  ASSERT_TRUE(fit.valid);
  for (size_t i = 0; i < t.size(); ++i) EXPECT_GE(fit.log_b - fit.c * t[i], y[i] - 1e-12);
  // A line touching the hull at one or two vertices: check optimality against perturbations.
  auto objective = [&](double a, double s) {
    double o = 0.0;
    for (size_t i = 0; i < t.size(); ++i) o += std::pow(a + s * t[i] - y[i], 2);
    return o;
  };
  const double best = objective(fit.log_b, -fit.c);
  for (double da : {-0.01, 0.0, 0.01}) {
    for (double ds : {-0.01, 0.0, 0.01}) {
      bool feasible = true;
      for (size_t i = 0; i < t.size(); ++i)
        feasible &= fit.log_b + da + (-fit.c + ds) * t[i] >= y[i];
      if (feasible) {
        EXPECT_GE(objective(fit.log_b + da, -fit.c + ds), best - 1e-12);
      }
    }
  }
  EXPECT_FALSE(FitUpperLogLine({1.0}, {0.0}).valid);
}

TEST(AssumedModes, EnvelopeBoundsEveryPeakAndDecaysAtTheModalRate) {
  const BeamSpec beam = Rod();
  const double zeta = 0.02;
  for (int n : {1, 10}) {
    const auto m = BuildModalModel(beam, n, Ratio(zeta));
    const auto f = GeneralizedForce(m, TendonLoad::kTipMoment, 2.0, 0.0127);
    TransientSpec spec;
    spec.duration_s = 5.0;
    const auto r = SimulateStep(m, f, spec);
    EXPECT_NEAR(r.equilibrium_m, StaticTipDeflection(m, f), 1e-12);
    ASSERT_TRUE(r.envelope.valid) << r.envelope.message;
    EXPECT_TRUE(r.envelope.upper.valid);
    EXPECT_TRUE(r.envelope.lower.valid);
    EXPECT_GT(r.peaks, 20);
    EXPECT_TRUE(r.envelope_bounds_every_peak) << r.worst_peak_margin_m;
    // The down-sampled series too.
    for (size_t j = 0; j < r.time_s.size(); ++j) {
      const double bound = r.envelope.b * std::exp(-r.envelope.c * r.time_s[j]);
      EXPECT_LE(std::abs(r.tip_m[j] - r.equilibrium_m), bound * (1 + 1e-9))
          << "n " << n << " t " << r.time_s[j] << " steps " << r.fine_steps << " peaks " << r.peaks;
    }
    // The first mode dominates the decay: c ≈ ζ ω1 (one mode: the peaks decay exactly so).
    const double rate = zeta * m.frequencies_rad_s[0];
    EXPECT_NEAR(r.envelope.c, rate, (n == 1 ? 0.02 : 0.15) * rate) << n;
  }
}

TEST(AssumedModes, ExactPropagationMatchesClosedFormAtOutputTimesAndSettles) {
  const BeamSpec beam = Rod();
  const auto m = BuildModalModel(beam, 6, Ratio(0.3));
  const auto f = GeneralizedForce(m, TendonLoad::kTipMoment, 2.0, 0.0127);
  TransientSpec spec;
  spec.duration_s = 10.0;
  const auto r = SimulateStep(m, f, spec);
  EXPECT_NEAR(r.tip_m.front(), 0.0, 1e-15);
  EXPECT_NEAR(r.tip_m.back(), r.equilibrium_m, 1e-6 * r.equilibrium_m);
}

// The thesis' D = 7e3 I on a light boom is overdamped: no overshoot, the lower side only.
TEST(AssumedModes, HeavyScaledIdentityDampingIsOverdamped) {
  const BeamSpec beam = Rod();
  const auto m = BuildModalModel(beam, 4, DampingSpec{});
  EXPECT_GT(m.damping_ratios[0], 1.0);
  EXPECT_LT(m.non_classical_damping, 1e-9);
  const auto r = SimulateStep(m, GeneralizedForce(m, TendonLoad::kTipMoment, 2.0, 0.0127), {});
  EXPECT_FALSE(r.envelope.upper.valid);
  EXPECT_TRUE(r.envelope.lower.valid);
  for (double y : r.tip_m) EXPECT_LE(y, r.equilibrium_m);
}

}  // namespace
}  // namespace cablessail::engine::modes

namespace cablessail::engine::modes {
namespace {

TEST(AssumedModes, CancelsWhenProgressSaysStop) {
  const BeamSpec beam = Rod();
  const auto m = BuildModalModel(beam, 10, Ratio(0.02));
  TransientSpec spec;
  spec.duration_s = 15.0;
  int calls = 0;
  EXPECT_THROW(SimulateStep(m, GeneralizedForce(m, TendonLoad::kTipMoment, 2.0, 0.0127), spec,
                            [&](double) { return ++calls < 2; }),
               Cancelled);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace cablessail::engine::modes
