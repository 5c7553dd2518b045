// Least-squares polynomial fits (thesis §3.2): y ≈ Σ_{j=0..k} c_j x^j.
// Solved stably: x is mapped affinely to t ∈ [-1, 1], the Vandermonde system in t is solved by
// column-pivoting Householder QR, and the coefficients are converted exactly (binomial expansion)
// back to the plain ascending power basis in the user's x, which is what is reported.
//   R² = 1 − SS_res / SS_tot on the fit data (constant y: 1 if the fit is exact to rounding).
//   RMSE = sqrt(mean((y − p(x))²)).
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine {

inline constexpr int kMaxPolyOrder = 10;

struct PolyFit {
  int order = 0;
  std::vector<double> coefficients;  // ascending powers of x: c0, c1, ..., ck
  double r2 = 0.0;
  double rmse_fit = 0.0;
  std::optional<double> rmse_validation;
  // 2-norm condition number of the scaled Vandermonde matrix (stability diagnostic).
  double condition_number = 0.0;
};

// Checks the data before a fit: equal lengths, finite values, at least order + 1 distinct x.
// Paths are "/x", "/y" relative to the data.
FieldErrors ValidateFitData(std::span<const double> x, std::span<const double> y, int order);

// Fits one polynomial. Returns nullopt and fills `errors` if the data cannot determine it
// (too few distinct points, rank-deficient system, non-finite input).
std::optional<PolyFit> FitPolynomial(std::span<const double> x, std::span<const double> y,
                                     int order, FieldErrors& errors);

// Horner evaluation of ascending-power coefficients.
double EvaluatePolynomial(std::span<const double> coefficients, double x);

double RootMeanSquareError(std::span<const double> coefficients, std::span<const double> x,
                           std::span<const double> y);

// The poly_fit kind's order selection: one series fitted at each of `orders`, the best order
// the lowest validation RMSE when validation data is given, otherwise the lowest Bayesian
// information criterion on the fit data (Schwarz 1978, for Gaussian residuals):
//   BIC = n ln(RSS / n) + (k + 1) ln n,  k the order, RSS = n rmse^2,
// with RSS floored at kBicRssFloor n so that data a polynomial fits exactly stays finite.
inline constexpr double kBicRssFloor = 1e-300;
inline constexpr const char* kBicRule = "lowest BIC on the fit data: n*ln(RSS/n) + (k+1)*ln(n)";
inline constexpr const char* kValidationRule = "lowest RMSE on the validation data";

double PolyFitBic(const PolyFit& fit, std::size_t points);

struct OrderSelection {
  std::vector<PolyFit> fits;  // in the order of `orders`; rmse_validation set with validation
  int best_order = -1;
  std::optional<std::size_t> failed;  // the index into `orders` whose fit failed (`errors` say why)
};
// validation_x empty: no validation data. on_fit is called after each fit and returns false to
// stop (Cancelled is thrown).
OrderSelection SelectPolynomialOrder(std::span<const double> x, std::span<const double> y,
                                     std::span<const int> orders,
                                     std::span<const double> validation_x,
                                     std::span<const double> validation_y, FieldErrors& errors,
                                     const std::function<bool()>& on_fit = {});

}  // namespace cablessail::engine
