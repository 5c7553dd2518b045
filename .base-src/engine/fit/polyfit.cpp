#include "engine/fit/polyfit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace cablessail::engine {

FieldErrors ValidateFitData(std::span<const double> x, std::span<const double> y, int order) {
  FieldErrors errors;
  if (order < 0 || order > kMaxPolyOrder) {
    errors.push_back({"/order", "must be between 0 and " + std::to_string(kMaxPolyOrder)});
    return errors;
  }
  if (x.size() != y.size()) {
    errors.push_back({"/y", "must have as many values as x (" + std::to_string(x.size()) +
                                "), has " + std::to_string(y.size())});
    return errors;
  }
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) errors.push_back({"/x/" + std::to_string(i), "must be finite"});
    if (!std::isfinite(y[i])) errors.push_back({"/y/" + std::to_string(i), "must be finite"});
  }
  if (!errors.empty()) return errors;
  const std::set<double> distinct(x.begin(), x.end());
  if (static_cast<int>(distinct.size()) < order + 1) {
    errors.push_back({"/x", "a fit of order " + std::to_string(order) + " needs at least " +
                                std::to_string(order + 1) + " distinct x values, has " +
                                std::to_string(distinct.size())});
  }
  return errors;
}

double EvaluatePolynomial(std::span<const double> coefficients, double x) {
  double value = 0.0;
  for (auto it = coefficients.rbegin(); it != coefficients.rend(); ++it) value = value * x + *it;
  return value;
}

double RootMeanSquareError(std::span<const double> coefficients, std::span<const double> x,
                           std::span<const double> y) {
  if (x.empty()) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    const double r = y[i] - EvaluatePolynomial(coefficients, x[i]);
    sum += r * r;
  }
  return std::sqrt(sum / static_cast<double>(x.size()));
}

std::optional<PolyFit> FitPolynomial(std::span<const double> x, std::span<const double> y,
                                     int order, FieldErrors& errors) {
  FieldErrors data_errors = ValidateFitData(x, y, order);
  if (!data_errors.empty()) {
    errors.insert(errors.end(), data_errors.begin(), data_errors.end());
    return std::nullopt;
  }
  const auto n = static_cast<Eigen::Index>(x.size());
  const int k = order;
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  const double center = 0.5 * (*lo + *hi);
  const double half = *hi > *lo ? 0.5 * (*hi - *lo) : 1.0;

  // Vandermonde in t = (x - center) / half ∈ [-1, 1].
  Eigen::MatrixXd vandermonde(n, k + 1);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = (x[i] - center) / half;
    double power = 1.0;
    for (int j = 0; j <= k; ++j) {
      vandermonde(i, j) = power;
      power *= t;
    }
    rhs(i) = y[i];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(vandermonde);
  if (qr.rank() < k + 1) {
    errors.push_back({"/x", "the order-" + std::to_string(k) +
                                " least-squares system is rank-deficient (rank " +
                                std::to_string(qr.rank()) + " < " + std::to_string(k + 1) + ")"});
    return std::nullopt;
  }
  const Eigen::VectorXd a = qr.solve(rhs);

  // p(x) = Σ_j a_j ((x - center)/half)^j  →  Σ_m c_m x^m by the binomial theorem.
  std::vector<double> c(k + 1, 0.0);
  for (int j = 0; j <= k; ++j) {
    const double scale = a(j) / std::pow(half, j);
    double binom = 1.0;  // C(j, m)
    for (int m = 0; m <= j; ++m) {
      c[m] += scale * binom * std::pow(-center, j - m);
      binom = binom * (j - m) / (m + 1);
    }
  }

  PolyFit fit;
  fit.order = k;
  fit.coefficients = c;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(vandermonde);
  const auto& sv = svd.singularValues();
  fit.condition_number = sv(sv.size() - 1) > 0 ? sv(0) / sv(sv.size() - 1) : INFINITY;

  // Residuals from the scaled form (better conditioned than re-evaluating the power basis).
  const Eigen::VectorXd residual = rhs - vandermonde * a;
  const double ss_res = residual.squaredNorm();
  const double mean = rhs.mean();
  const double ss_tot = (rhs.array() - mean).square().sum();
  // Constant y (variance at rounding level) leaves R² undefined: call it 1 when the fit is
  // exact to rounding too, 0 otherwise, rather than dividing rounding noise by rounding noise.
  const double rounding = std::pow(1e-12 * rhs.cwiseAbs().maxCoeff(), 2) * static_cast<double>(n);
  if (ss_tot <= rounding) {
    fit.r2 = ss_res <= rounding ? 1.0 : 0.0;
  } else {
    fit.r2 = 1.0 - ss_res / ss_tot;
  }
  fit.rmse_fit = std::sqrt(ss_res / static_cast<double>(n));
  return fit;
}

double PolyFitBic(const PolyFit& fit, std::size_t points) {
  const double n = static_cast<double>(points);
  const double rss = std::max(fit.rmse_fit * fit.rmse_fit * n, kBicRssFloor * n);
  return n * std::log(rss / n) + (fit.order + 1) * std::log(n);
}

OrderSelection SelectPolynomialOrder(std::span<const double> x, std::span<const double> y,
                                     std::span<const int> orders,
                                     std::span<const double> validation_x,
                                     std::span<const double> validation_y, FieldErrors& errors,
                                     const std::function<bool()>& on_fit) {
  OrderSelection out;
  const bool has_validation = !validation_x.empty();
  double best_score = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < orders.size(); ++i) {
    auto fit = FitPolynomial(x, y, orders[i], errors);
    if (!fit) {
      out.failed = i;
      return out;
    }
    double score;
    if (has_validation) {
      const double rmse = RootMeanSquareError(fit->coefficients, validation_x, validation_y);
      fit->rmse_validation = rmse;
      score = rmse;
    } else {
      score = PolyFitBic(*fit, x.size());
    }
    if (score < best_score) {
      best_score = score;
      out.best_order = orders[i];
    }
    out.fits.push_back(std::move(*fit));
    if (on_fit && !on_fit()) throw Cancelled{};
  }
  return out;
}

}  // namespace cablessail::engine
