// Load models for the motor simulation: fitting a boom tension sweep into the load polynomial of
// the motor run (thesis §5.5–5.6), and the thesis' load polynomials and cable-stretch ratios.
//
// A boom statics sweep gives, per sample, the cable-length change Δc [m] (sign already chosen so
// that winding in is positive), the cable tension T [N] and optionally the tip deflection x1 [m].
// Through the winch (Eq 5.45): motor position p = Δc / r [rad], load torque Tl = T·r [N·m].
// Least squares (column-scaled Vandermonde, Householder QR) fits
//   Tl(p) = Σ_{k≤n} a_k p^k        (Eq 5.42 with n = 3, Eq 5.53 with n = 6)
//   x1(Tl) = Σ_{k≤n} b_k Tl^k      (Eq 5.54)
// and reports RMSE, max error and R² on the sweep points.
#pragma once

#include <vector>

#include "engine/common/status.hpp"
#include "engine/motor/motor_sim.hpp"

namespace cablessail::engine::motor {

struct PolynomialFit {
  std::vector<double> coefficients;  // ascending powers
  double rmse = 0;                   // in the fitted quantity's unit
  double max_abs_error = 0;
  double r_squared = 0;
};

// Least-squares polynomial of order `order` through (x, y). Fails (verdict) if the samples are
// too few, not finite or the system is rank deficient.
PolynomialFit FitPolynomial(const std::vector<double>& x, const std::vector<double>& y, int order,
                            Verdict* verdict);

struct BoomSweep {
  std::vector<double> cable_change_m;    // Δc, positive = wound in
  std::vector<double> tension_n;         // cable tension
  std::vector<double> tip_deflection_m;  // optional (empty), same length when given
  FieldErrors Validate() const;
};

struct LoadFit {
  MotorLoad load;        // torque_poly_nm (and tip_deflection_poly_m when a deflection was given)
  PolynomialFit torque;  // Tl(p) fit, N·m
  PolynomialFit tip;     // x1(Tl) fit, m (empty coefficients if no deflection given)
  Verdict verdict;
};

// §5.6: order 6 by default; η (cable_stretch_ratio) set on the returned load.
LoadFit FitLoadFromBoomSweep(const BoomSweep& sweep, double winch_radius_m, int order = 6,
                             double cable_stretch_ratio = 1.0);

// Eq 5.53–5.54 (polycarbonate beam, 0–200 N, 801 Chebyshev nodes, order 6).
MotorLoad ThesisPolycarbonateLoad();

// Table 5.9: motor set point [rad] → cable-stretch position ratio η (experiment / simulation).
struct StretchRatioEntry {
  double setpoint_rad;
  double ratio;
};
inline constexpr StretchRatioEntry kThesisStretchRatios[] = {
    {1.2566, 0.1584}, {2.5133, 0.2917}, {3.7699, 0.4070}};

}  // namespace cablessail::engine::motor
