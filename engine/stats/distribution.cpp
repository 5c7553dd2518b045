// Input distributions: Boost.Math quantiles and closed-form moments (see distribution.hpp).
#include "engine/stats/distribution.hpp"

#include <algorithm>
#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/triangular.hpp>
#include <boost/math/distributions/uniform.hpp>
#include <cmath>
#include <limits>

namespace cablessail::engine::stats {
namespace {

// Lognormal's log-space parameters from the value's mean and sd.
std::pair<double, double> LogParams(const Distribution& d) {
  const double s2 = std::log1p((d.sd / d.mean) * (d.sd / d.mean));
  return {std::log(d.mean) - 0.5 * s2, std::sqrt(s2)};
}

struct TruncatedNormal {
  double alpha, beta, z, phi_alpha, phi_beta, cdf_alpha;
};

TruncatedNormal Truncation(const Distribution& d) {
  const boost::math::normal_distribution<double> unit;
  TruncatedNormal t{};
  t.alpha = (d.min - d.mean) / d.sd;
  t.beta = (d.max - d.mean) / d.sd;
  t.cdf_alpha = boost::math::cdf(unit, t.alpha);
  t.z = boost::math::cdf(unit, t.beta) - t.cdf_alpha;
  t.phi_alpha = boost::math::pdf(unit, t.alpha);
  t.phi_beta = boost::math::pdf(unit, t.beta);
  return t;
}

bool Finite(const Distribution& d) {
  return std::isfinite(d.mean) && std::isfinite(d.sd) && std::isfinite(d.min) &&
         std::isfinite(d.max) && std::isfinite(d.mode);
}

}  // namespace

DistributionError CheckDistribution(const Distribution& d) {
  if (!Finite(d)) return {"", "parameters must be finite numbers"};
  switch (d.type) {
    case DistributionType::kNormal:
      if (!(d.sd > 0)) return {"sd", "must be > 0"};
      break;
    case DistributionType::kLognormal:
      if (!(d.mean > 0)) return {"mean", "must be > 0 (the mean of the value, not of its log)"};
      if (!(d.sd > 0)) return {"sd", "must be > 0"};
      break;
    case DistributionType::kUniform:
      if (!(d.min < d.max)) return {"max", "must be greater than min"};
      break;
    case DistributionType::kTruncatedNormal: {
      if (!(d.sd > 0)) return {"sd", "must be > 0"};
      if (!(d.min < d.max)) return {"max", "must be greater than min"};
      // A window far in one tail has no probability in double precision: nothing to sample.
      if (!(Truncation(d).z > 1e-12)) return {"", "min..max holds no probability of N(mean, sd)"};
      break;
    }
    case DistributionType::kTriangular:
      if (!(d.min < d.max)) return {"max", "must be greater than min"};
      if (!(d.mode >= d.min && d.mode <= d.max)) return {"mode", "must lie in [min, max]"};
      break;
  }
  return {};
}

double DistributionQuantile(const Distribution& d, double u) {
  u = std::clamp(u, std::numeric_limits<double>::min(),
                 std::nextafter(1.0, 0.0));  // quantile(0) and quantile(1) are infinite
  switch (d.type) {
    case DistributionType::kNormal:
      return boost::math::quantile(boost::math::normal_distribution<double>(d.mean, d.sd), u);
    case DistributionType::kLognormal: {
      const auto [mu, sigma] = LogParams(d);
      return boost::math::quantile(boost::math::lognormal_distribution<double>(mu, sigma), u);
    }
    case DistributionType::kUniform:
      return boost::math::quantile(boost::math::uniform_distribution<double>(d.min, d.max), u);
    case DistributionType::kTruncatedNormal: {
      const TruncatedNormal t = Truncation(d);
      const double p = std::clamp(t.cdf_alpha + u * t.z, std::numeric_limits<double>::min(),
                                  std::nextafter(1.0, 0.0));
      const double x =
          d.mean + d.sd * boost::math::quantile(boost::math::normal_distribution<double>(), p);
      return std::clamp(x, d.min, d.max);  // rounding of Φ near the window's ends
    }
    case DistributionType::kTriangular:
      return boost::math::quantile(
          boost::math::triangular_distribution<double>(d.min, d.mode, d.max), u);
  }
  return d.mean;
}

double DistributionMean(const Distribution& d) {
  switch (d.type) {
    case DistributionType::kNormal:
    case DistributionType::kLognormal:
      return d.mean;
    case DistributionType::kUniform:
      return 0.5 * (d.min + d.max);
    case DistributionType::kTruncatedNormal: {
      const TruncatedNormal t = Truncation(d);
      return d.mean + d.sd * (t.phi_alpha - t.phi_beta) / t.z;
    }
    case DistributionType::kTriangular:
      return (d.min + d.mode + d.max) / 3.0;
  }
  return d.mean;
}

double DistributionSd(const Distribution& d) {
  switch (d.type) {
    case DistributionType::kNormal:
    case DistributionType::kLognormal:
      return d.sd;
    case DistributionType::kUniform:
      return (d.max - d.min) / std::sqrt(12.0);
    case DistributionType::kTruncatedNormal: {
      const TruncatedNormal t = Truncation(d);
      const double r = (t.phi_alpha - t.phi_beta) / t.z;
      return d.sd * std::sqrt(1.0 + (t.alpha * t.phi_alpha - t.beta * t.phi_beta) / t.z - r * r);
    }
    case DistributionType::kTriangular: {
      const double a = d.min, b = d.max, c = d.mode;
      return std::sqrt((a * a + b * b + c * c - a * b - a * c - b * c) / 18.0);
    }
  }
  return d.sd;
}

}  // namespace cablessail::engine::stats
