// Input distributions of a sampling sweep's axes: a unit-cube coordinate u in (0, 1) mapped to a
// value by the distribution's inverse CDF (Boost.Math quantiles), with the closed-form mean and
// standard deviation the tests and docs compare sample moments to. Units are the axis' own.
//   normal            N(mean, sd²)
//   lognormal         exp(N(μ, σ²)) with `mean` and `sd` OF THE VALUE (not of its log):
//                     σ² = ln(1 + sd²/mean²), μ = ln(mean) − σ²/2
//   uniform           U(min, max)
//   truncated_normal  N(mean, sd²) conditioned on min ≤ x ≤ max:
//                     x = mean + sd·Φ⁻¹(Φ(α) + u·(Φ(β) − Φ(α))), α = (min−mean)/sd, β =
//                     (max−mean)/sd
//   triangular        min ≤ mode ≤ max
#pragma once

#include <string>

#include "engine/common/named_enum.hpp"

namespace cablessail::engine::stats {

enum class DistributionType { kNormal, kLognormal, kUniform, kTruncatedNormal, kTriangular };
inline constexpr NamedEnum<DistributionType, 5> kDistributionNames({{
    {DistributionType::kNormal, "normal"},
    {DistributionType::kLognormal, "lognormal"},
    {DistributionType::kUniform, "uniform"},
    {DistributionType::kTruncatedNormal, "truncated_normal"},
    {DistributionType::kTriangular, "triangular"},
}});
static_assert(kDistributionNames.IsDense(), "every DistributionType named, in declaration order");

struct Distribution {
  DistributionType type = DistributionType::kNormal;
  double mean = 0.0, sd = 0.0;  // normal, lognormal (of the value), truncated_normal (parent)
  double min = 0.0, max = 0.0;  // uniform, truncated_normal, triangular
  double mode = 0.0;            // triangular
};

// The rule `d` breaks ("" when it is a valid distribution): sd > 0, min < max, lognormal
// mean > 0, triangular min ≤ mode ≤ max, every parameter finite. `field` names the parameter.
struct DistributionError {
  std::string field, message;
};
DistributionError CheckDistribution(const Distribution& d);

// The value at probability u ∈ (0, 1) (inverse CDF); u is clamped into (0, 1) by one ulp.
double DistributionQuantile(const Distribution& d, double u);
double DistributionMean(const Distribution& d);
double DistributionSd(const Distribution& d);

}  // namespace cablessail::engine::stats
