// Moments, quantiles, proportion intervals and Sobol' indices (see estimators.hpp).
#include "engine/stats/estimators.hpp"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>
#include <random>

namespace cablessail::engine::stats {
namespace {

// A uniform index in [0, n) from one 64-bit draw (the modulo bias is below n / 2^64, far under
// any bootstrap's own noise) — platform-independent, unlike std's distributions.
std::size_t Draw(std::mt19937_64& rng, std::size_t n) {
  return static_cast<std::size_t>(rng() % static_cast<std::uint64_t>(n));
}

// The percentile interval of `replicates` (sorted here) at level `confidence`.
Interval Percentile(std::vector<double>& replicates, double confidence) {
  std::sort(replicates.begin(), replicates.end());
  const double tail = 0.5 * (1.0 - confidence);
  return {EmpiricalQuantile(replicates, tail), EmpiricalQuantile(replicates, 1.0 - tail)};
}

double NormalZ(double confidence) {
  return boost::math::quantile(boost::math::normal_distribution<double>(), 0.5 + 0.5 * confidence);
}

}  // namespace

Interval ProportionInterval(long long successes, long long trials, double confidence,
                            ProportionMethod method) {
  const double n = static_cast<double>(trials), k = static_cast<double>(successes);
  if (method == ProportionMethod::kClopperPearson) {
    using B = boost::math::binomial_distribution<double>;
    const double alpha_2 = 0.5 * (1.0 - confidence);
    return {successes == 0 ? 0.0 : B::find_lower_bound_on_p(n, k, alpha_2),
            successes == trials ? 1.0 : B::find_upper_bound_on_p(n, k, alpha_2)};
  }
  const double z = NormalZ(confidence), p = k / n, z2n = z * z / n;
  const double centre = (p + 0.5 * z2n) / (1.0 + z2n);
  const double half = z * std::sqrt(p * (1.0 - p) / n + 0.25 * z2n / n) / (1.0 + z2n);
  // (at k = 0 and k = n the bounds are 0 and 1 exactly, not their rounding)
  return {successes == 0 ? 0.0 : std::max(0.0, centre - half),
          successes == trials ? 1.0 : std::min(1.0, centre + half)};
}

Moments SampleMoments(const std::vector<double>& values) {
  const double n = static_cast<double>(values.size());
  const double mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double ss = 0.0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return {mean, values.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0};
}

double EmpiricalQuantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

std::vector<QuantileEstimate> BootstrapQuantiles(std::vector<double> values,
                                                 const std::vector<double>& ps, int resamples,
                                                 double confidence, std::uint64_t seed) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  // A resample of a sorted sample is a count per sorted index; its order statistics come from a
  // walk over the counts, so no resample is ever sorted (O(n) per resample).
  std::vector<std::vector<double>> replicates(ps.size());
  std::vector<std::uint32_t> counts(n);
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> order(ps.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return ps[a] < ps[b]; });
  for (int r = 0; r < resamples; ++r) {
    std::fill(counts.begin(), counts.end(), 0u);
    for (std::size_t i = 0; i < n; ++i) ++counts[Draw(rng, n)];
    // The value at rank `rank` (0-based) of the resample: walk on from (at, seen).
    std::size_t at = 0, seen = counts[0];
    auto value_at = [&](std::size_t rank) {
      while (seen <= rank) seen += counts[++at];
      return values[at];
    };
    for (std::size_t q : order) {
      const double h = (static_cast<double>(n) - 1.0) * std::clamp(ps[q], 0.0, 1.0);
      const std::size_t lo = static_cast<std::size_t>(std::floor(h));
      const double v_lo = value_at(lo);
      const double v_hi = value_at(std::min(lo + 1, n - 1));
      replicates[q].push_back(v_lo + (h - static_cast<double>(lo)) * (v_hi - v_lo));
    }
  }
  std::vector<QuantileEstimate> out;
  for (std::size_t q = 0; q < ps.size(); ++q) {
    QuantileEstimate e;
    e.p = ps[q];
    e.value = EmpiricalQuantile(values, ps[q]);
    e.ci = resamples > 0 ? Percentile(replicates[q], confidence) : Interval{e.value, e.value};
    out.push_back(e);
  }
  return out;
}

namespace {

// First and total indices of input i over the base samples `rows`.
std::pair<double, double> SobolOnce(const std::vector<double>& f_a, const std::vector<double>& f_b,
                                    const std::vector<double>& f_abi,
                                    const std::vector<std::size_t>& rows) {
  double mean = 0.0;
  for (std::size_t j : rows) mean += f_a[j] + f_b[j];
  mean /= 2.0 * static_cast<double>(rows.size());
  double var = 0.0, first = 0.0, total = 0.0;
  for (std::size_t j : rows) {
    var += (f_a[j] - mean) * (f_a[j] - mean) + (f_b[j] - mean) * (f_b[j] - mean);
    // f(B) centred: the same expectation (Σ (f(AB_i) − f(A)) has mean zero), but without the
    // mean² / variance inflation of the raw product when the output's mean is far from zero.
    first += (f_b[j] - mean) * (f_abi[j] - f_a[j]);
    total += (f_a[j] - f_abi[j]) * (f_a[j] - f_abi[j]);
  }
  const double n = static_cast<double>(rows.size());
  var /= 2.0 * n - 1.0;
  if (!(var > 0.0)) return {0.0, 0.0};
  return {first / n / var, 0.5 * total / n / var};
}

}  // namespace

std::vector<SobolIndex> SobolIndices(const std::vector<double>& f_a, const std::vector<double>& f_b,
                                     const std::vector<std::vector<double>>& f_ab, int resamples,
                                     double confidence, std::uint64_t seed) {
  const std::size_t n = f_a.size();
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<SobolIndex> out(f_ab.size());
  std::vector<std::vector<double>> first_reps(f_ab.size()), total_reps(f_ab.size());
  for (std::size_t i = 0; i < f_ab.size(); ++i) {
    std::tie(out[i].first, out[i].total) = SobolOnce(f_a, f_b, f_ab[i], all);
  }
  // Every input is resampled over the same base-sample draws (the indices' joint uncertainty).
  std::mt19937_64 rng(seed);
  std::vector<std::size_t> rows(n);
  for (int r = 0; r < resamples; ++r) {
    for (auto& j : rows) j = Draw(rng, n);
    for (std::size_t i = 0; i < f_ab.size(); ++i) {
      const auto [s, st] = SobolOnce(f_a, f_b, f_ab[i], rows);
      first_reps[i].push_back(s);
      total_reps[i].push_back(st);
    }
  }
  for (std::size_t i = 0; i < f_ab.size() && resamples > 0; ++i) {
    out[i].first_ci = Percentile(first_reps[i], confidence);
    out[i].total_ci = Percentile(total_reps[i], confidence);
  }
  return out;
}

std::vector<ConvergenceRow> ProportionConvergence(const std::vector<bool>& events,
                                                  double confidence, ProportionMethod method) {
  std::vector<ConvergenceRow> rows;
  long long hits = 0;
  const long long n = static_cast<long long>(events.size());
  long long next = 64;
  for (long long i = 0; i < n; ++i) {
    hits += events[i] ? 1 : 0;
    const long long count = i + 1;
    if (count == next || count == n) {
      const double p = static_cast<double>(hits) / static_cast<double>(count);
      rows.push_back({count, p, ProportionInterval(hits, count, confidence, method)});
      if (count == next) next *= 2;
    }
  }
  return rows;
}

}  // namespace cablessail::engine::stats
