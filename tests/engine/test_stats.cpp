// engine/stats: distributions against their closed-form moments, Sobol' points' stratification,
// proportion intervals' coverage on simulated Bernoulli draws, bootstrap quantiles, and the
// Ishigami function's Sobol' indices from a Saltelli design against their closed forms.
#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "engine/stats/distribution.hpp"
#include "engine/stats/estimators.hpp"
#include "engine/stats/sequences.hpp"

namespace cablessail::engine::stats {
namespace {

constexpr double kPi = std::numbers::pi;

double Unit(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

// Sample mean and sd of n draws of `d` lie within 4 standard errors of the closed forms (the sd's
// standard error from the sample's fourth central moment).
void ExpectMomentsWithinSamplingError(const Distribution& d) {
  std::mt19937_64 rng(11);
  const int n = 20000;
  std::vector<double> x(n);
  for (auto& v : x) v = DistributionQuantile(d, Unit(rng));
  const Moments m = SampleMoments(x);
  double m4 = 0.0;
  for (double v : x) m4 += std::pow(v - m.mean, 4) / n;
  const double se_mean = m.sd / std::sqrt(n);
  const double se_sd = std::sqrt((m4 - std::pow(m.sd, 4)) / (4.0 * n * m.sd * m.sd));
  const char* name = kDistributionNames.Name(d.type);
  EXPECT_NEAR(m.mean, DistributionMean(d), 4 * se_mean) << name;
  EXPECT_NEAR(m.sd, DistributionSd(d), 4 * se_sd) << name;
}

TEST(StatsDistribution, EachTypeMatchesItsMomentsWithinSamplingError) {
  ExpectMomentsWithinSamplingError({DistributionType::kNormal, 0.02, 0.002});
  ExpectMomentsWithinSamplingError({DistributionType::kLognormal, 5.0, 1.5});
  ExpectMomentsWithinSamplingError({DistributionType::kUniform, 0, 0, 1.8, 2.2});
  ExpectMomentsWithinSamplingError({DistributionType::kTruncatedNormal, 1.0, 0.5, 0.8, 2.0});
  ExpectMomentsWithinSamplingError({DistributionType::kTriangular, 0, 0, 1.0, 4.0, 1.5});
}

TEST(StatsDistribution, LognormalMeanAndSdAreOfTheValue) {
  const Distribution d{DistributionType::kLognormal, 5.0, 1.5};
  // The median of exp(N(μ, σ²)) is e^μ with μ = ln(mean) − σ²/2, σ² = ln(1 + sd²/mean²).
  const double s2 = std::log(1.0 + 0.09);
  EXPECT_NEAR(DistributionQuantile(d, 0.5), 5.0 * std::exp(-0.5 * s2), 1e-12);
}

TEST(StatsDistribution, TruncatedNormalStaysInItsWindow) {
  const Distribution d{DistributionType::kTruncatedNormal, 0.0, 1.0, -0.5, 3.0};
  EXPECT_GE(DistributionQuantile(d, 1e-300), -0.5);
  EXPECT_LE(DistributionQuantile(d, 1.0), 3.0);
  EXPECT_NEAR(DistributionQuantile(d, 0.0), -0.5, 1e-9);
}

TEST(StatsDistribution, ChecksNameTheBrokenParameter) {
  EXPECT_EQ(CheckDistribution({DistributionType::kNormal, 1.0, 0.0}).field, "sd");
  EXPECT_EQ(CheckDistribution({DistributionType::kNormal, 1.0, -1.0}).field, "sd");
  EXPECT_EQ(CheckDistribution({DistributionType::kUniform, 0, 0, 2.0, 2.0}).field, "max");
  EXPECT_EQ(CheckDistribution({DistributionType::kLognormal, -1.0, 1.0}).field, "mean");
  EXPECT_EQ(CheckDistribution({DistributionType::kTriangular, 0, 0, 0.0, 1.0, 2.0}).field, "mode");
  EXPECT_FALSE(
      CheckDistribution({DistributionType::kTruncatedNormal, 0, 1, 40.0, 41.0}).message.empty());
  EXPECT_TRUE(CheckDistribution({DistributionType::kNormal, 1.0, 0.1}).message.empty());
}

TEST(StatsSobol, EveryPowerOfTwoBlockIsStratifiedInEachDimension) {
  const int n = 1024, dims = 6;
  const auto p = ScrambledSobolPoints(dims, 0, n, 7);
  for (int k = 0; k < dims; ++k) {
    std::set<int> cells;
    for (const auto& row : p) {
      ASSERT_GT(row[k], 0.0);
      ASSERT_LT(row[k], 1.0);
      cells.insert(static_cast<int>(row[k] * n));
    }
    EXPECT_EQ(cells.size(), static_cast<size_t>(n)) << "dimension " << k;
  }
  EXPECT_EQ(p, ScrambledSobolPoints(dims, 0, n, 7));
  EXPECT_NE(p, ScrambledSobolPoints(dims, 0, n, 8));
  // Continuing the sequence gives the same points as one long draw.
  const auto tail = ScrambledSobolPoints(dims, 1000, 24, 7);
  EXPECT_EQ(tail[0], p[1000]);
  EXPECT_EQ(tail[23], p[1023]);
}

TEST(StatsSobol, SaltelliDesignLaysOutABAndABi) {
  const auto rows = SaltelliDesign(3, 0, 4, 5);
  ASSERT_EQ(rows.size(), 4u * 5u);
  for (int j = 0; j < 4; ++j) {
    const auto &a = rows[j * 5], &b = rows[j * 5 + 1];
    for (int i = 0; i < 3; ++i) {
      const auto& abi = rows[j * 5 + 2 + i];
      for (int k = 0; k < 3; ++k) EXPECT_EQ(abi[k], k == i ? b[k] : a[k]);
    }
  }
}

// Coverage of 95 % intervals over simulated Bernoulli(p) samples of size n: Clopper–Pearson is
// conservative (≥ 95 %); Wilson's coverage oscillates about the nominal level, down to about 93 %
// once n·p ≥ 5 and to about 92 % below (Brown, Cai & DasGupta 2001, Fig. 4). 4000 repeats: a 3σ
// band of the simulation is ±1 %.
double Coverage(double p, int n, ProportionMethod method) {
  std::vector<Interval> by_k;  // the interval for each possible count, computed once
  for (int k = 0; k <= n; ++k) by_k.push_back(ProportionInterval(k, n, 0.95, method));
  std::mt19937_64 rng(static_cast<std::uint64_t>(p * 1e6) + static_cast<std::uint64_t>(n));
  int covered = 0;
  const int repeats = 4000;
  for (int r = 0; r < repeats; ++r) {
    int k = 0;
    for (int i = 0; i < n; ++i) k += Unit(rng) < p ? 1 : 0;
    covered += (by_k[k].low <= p && p <= by_k[k].high) ? 1 : 0;
  }
  return static_cast<double>(covered) / repeats;
}

TEST(StatsProportion, IntervalsCoverOnSimulatedBernoulliDraws) {
  double wilson_sum = 0.0;
  int cases = 0;
  for (double p : {0.02, 0.1837, 0.5, 0.9}) {
    for (int n : {50, 400}) {
      EXPECT_GE(Coverage(p, n, ProportionMethod::kClopperPearson), 0.95 - 0.01) << p << " " << n;
      const double wilson = Coverage(p, n, ProportionMethod::kWilson);
      EXPECT_GE(wilson, (n * p >= 5 ? 0.93 : 0.92) - 0.01) << p << " " << n;
      wilson_sum += wilson;
      ++cases;
    }
  }
  EXPECT_NEAR(wilson_sum / cases, 0.95, 0.01);  // Wilson is right on average
}

TEST(StatsProportion, SoundAtZeroAndAll) {
  for (auto method : {ProportionMethod::kWilson, ProportionMethod::kClopperPearson}) {
    const Interval none = ProportionInterval(0, 200, 0.95, method);
    EXPECT_EQ(none.low, 0.0);
    EXPECT_GT(none.high, 0.0);
    EXPECT_LT(none.high, 0.03);
    const Interval all = ProportionInterval(200, 200, 0.95, method);
    EXPECT_EQ(all.high, 1.0);
    EXPECT_LT(all.low, 1.0);
  }
  // Clopper–Pearson at k = 0: (α/2)^(1/n) closed form for the upper bound.
  EXPECT_NEAR(ProportionInterval(0, 200, 0.95, ProportionMethod::kClopperPearson).high,
              1.0 - std::pow(0.025, 1.0 / 200), 1e-10);
}

TEST(StatsQuantiles, BootstrapIntervalsHoldTheNormalQuantiles) {
  std::mt19937_64 rng(3);
  const boost::math::normal_distribution<double> unit;
  std::vector<double> x(4000);
  for (auto& v : x) v = boost::math::quantile(unit, Unit(rng));
  const auto q = BootstrapQuantiles(x, {0.05, 0.5, 0.95}, 400, 0.95, 9);
  ASSERT_EQ(q.size(), 3u);
  for (const auto& e : q) {
    const double truth = boost::math::quantile(unit, e.p);
    EXPECT_LE(e.ci.low, truth) << e.p;
    EXPECT_GE(e.ci.high, truth) << e.p;
    EXPECT_LE(e.ci.low, e.value);
    EXPECT_GE(e.ci.high, e.value);
    EXPECT_LT(e.ci.high - e.ci.low, 0.25);
  }
  EXPECT_EQ(EmpiricalQuantile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);
}

// Ishigami: f = sin x1 + a sin² x2 + b x3⁴ sin x1, x_i ~ U(−π, π), a = 7, b = 0.1. Closed forms:
// V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V3 = 0, V13 = 8b²π⁸/225.
TEST(StatsSobolIndices, IshigamiIndicesLieInTheirIntervals) {
  const double a = 7.0, b = 0.1;
  const double v = a * a / 8 + b * std::pow(kPi, 4) / 5 + b * b * std::pow(kPi, 8) / 18 + 0.5;
  const double v1 = 0.5 * std::pow(1 + b * std::pow(kPi, 4) / 5, 2), v2 = a * a / 8;
  const double v13 = 8 * b * b * std::pow(kPi, 8) / 225;
  const double first[3] = {v1 / v, v2 / v, 0.0};
  const double total[3] = {(v1 + v13) / v, v2 / v, v13 / v};
  const int n = 8192, d = 3;
  const auto rows = SaltelliDesign(d, 0, n, 2024);
  const Distribution x{DistributionType::kUniform, 0, 0, -kPi, kPi};
  std::vector<double> f_a(n), f_b(n);
  std::vector<std::vector<double>> f_ab(d, std::vector<double>(n));
  for (int j = 0; j < n; ++j) {
    for (int r = 0; r < d + 2; ++r) {
      const auto& u = rows[j * (d + 2) + r];
      const double x1 = DistributionQuantile(x, u[0]), x2 = DistributionQuantile(x, u[1]),
                   x3 = DistributionQuantile(x, u[2]);
      const double f =
          std::sin(x1) + a * std::pow(std::sin(x2), 2) + b * std::pow(x3, 4) * std::sin(x1);
      (r == 0 ? f_a[j] : r == 1 ? f_b[j] : f_ab[r - 2][j]) = f;
    }
  }
  const auto s = SobolIndices(f_a, f_b, f_ab, 300, 0.95, 1);
  ASSERT_EQ(s.size(), 3u);
  for (int i = 0; i < d; ++i) {
    EXPECT_LE(s[i].first_ci.low, first[i]) << "S" << i + 1;
    EXPECT_GE(s[i].first_ci.high, first[i]) << "S" << i + 1;
    EXPECT_LE(s[i].total_ci.low, total[i]) << "ST" << i + 1;
    EXPECT_GE(s[i].total_ci.high, total[i]) << "ST" << i + 1;
    EXPECT_LT(s[i].total_ci.high - s[i].total_ci.low, 0.1) << "ST" << i + 1;
  }
}

TEST(StatsConvergence, RowsAtPowersOfTwoAndTheEnd) {
  std::vector<bool> events(1000);
  for (size_t i = 0; i < events.size(); ++i) events[i] = i % 4 == 0;
  const auto rows = ProportionConvergence(events, 0.95, ProportionMethod::kWilson);
  ASSERT_EQ(rows.size(), 5u);  // 64 128 256 512 1000
  EXPECT_EQ(rows.front().samples, 64);
  EXPECT_EQ(rows.back().samples, 1000);
  EXPECT_DOUBLE_EQ(rows.back().probability, 0.25);
  EXPECT_LT(rows.back().ci.low, 0.25);
  EXPECT_GT(rows.back().ci.high, 0.25);
}

}  // namespace
}  // namespace cablessail::engine::stats
