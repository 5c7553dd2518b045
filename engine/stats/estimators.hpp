// Estimators over a sampling sweep's outputs: moments, empirical quantiles with seeded bootstrap
// intervals, binomial proportions with Wilson or Clopper–Pearson intervals, and Sobol' indices
// from a Saltelli design. Pure functions of their inputs (a seed makes a bootstrap repeatable).
//   Wilson score interval:  (p̂ + z²/2n ± z·sqrt(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n)
//   Clopper–Pearson:        Beta(α/2; k, n−k+1) .. Beta(1−α/2; k+1, n−k)  (Boost.Math's
//                           binomial bounds); both stay inside [0, 1] and are sound at k = 0, n.
//   Empirical quantile:     linear interpolation between order statistics at h = (n−1)p
//                           (Hyndman–Fan type 7).
//   Sobol' indices (Saltelli et al. 2010, Table 2), with V = Var(f(A) ∪ f(B)):
//     first order  S_i  = (1/N) Σ_j (f(B)_j − f̄) (f(AB^(i))_j − f(A)_j) / V  (Saltelli 2010,
//                  with f(B) centred on the mean f̄ of f(A) ∪ f(B): same expectation, less variance)
//     total        ST_i = (1/2N) Σ_j (f(A)_j − f(AB^(i))_j)² / V             (Jansen 1999)
//   Bootstrap intervals are percentile intervals over `resamples` resamples (with replacement)
//   of the sample (quantiles) or of the base samples j (Sobol' indices).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/common/named_enum.hpp"

namespace cablessail::engine::stats {

struct Interval {
  double low = 0.0, high = 0.0;
};

enum class ProportionMethod { kWilson, kClopperPearson };
inline constexpr NamedEnum<ProportionMethod, 2> kProportionMethodNames({{
    {ProportionMethod::kWilson, "wilson"},
    {ProportionMethod::kClopperPearson, "clopper_pearson"},
}});
static_assert(kProportionMethodNames.IsDense(), "every ProportionMethod named, in order");

// Two-sided interval of level `confidence` for a proportion of `successes` in `trials` (> 0).
Interval ProportionInterval(long long successes, long long trials, double confidence,
                            ProportionMethod method);

struct Moments {
  double mean = 0.0, sd = 0.0;  // sd with n − 1 (0 for a single value)
};
Moments SampleMoments(const std::vector<double>& values);  // values non-empty

// Type-7 quantile of ascending `sorted` (non-empty) at p ∈ [0, 1].
double EmpiricalQuantile(const std::vector<double>& sorted, double p);

struct QuantileEstimate {
  double p = 0.0, value = 0.0;
  Interval ci;  // percentile bootstrap
};
// The quantiles `ps` of `values` (non-empty) with bootstrap intervals of level `confidence`.
std::vector<QuantileEstimate> BootstrapQuantiles(std::vector<double> values,
                                                 const std::vector<double>& ps, int resamples,
                                                 double confidence, std::uint64_t seed);

struct SobolIndex {
  double first = 0.0, total = 0.0;
  Interval first_ci, total_ci;
};
// f_a, f_b: f at A_j and B_j; f_ab[i]: f at AB^(i)_j, j = 0..N−1 (N ≥ 2, all of equal length).
// One index per input; all zero when f is constant (V = 0).
std::vector<SobolIndex> SobolIndices(const std::vector<double>& f_a, const std::vector<double>& f_b,
                                     const std::vector<std::vector<double>>& f_ab, int resamples,
                                     double confidence, std::uint64_t seed);

struct ConvergenceRow {
  long long samples = 0;
  double probability = 0.0;
  Interval ci;
};
// The running estimate of P(event) over the first n samples (in sample order) at n = 64, 128,
// 256, ... and at the full count, with intervals of `method`.
std::vector<ConvergenceRow> ProportionConvergence(const std::vector<bool>& events,
                                                  double confidence, ProportionMethod method);

}  // namespace cablessail::engine::stats
