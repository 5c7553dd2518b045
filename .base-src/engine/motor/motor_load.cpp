#include "engine/motor/motor_load.hpp"

#include <algorithm>
#include <cmath>

#include "engine/fit/polyfit.hpp"

namespace cablessail::engine::motor {

PolynomialFit FitPolynomial(const std::vector<double>& x, const std::vector<double>& y, int order,
                            Verdict* verdict) {
  // The project's one least-squares fit (engine/fit/polyfit: scaled QR), plus the max error.
  PolynomialFit fit;
  Verdict v;
  FieldErrors errors;
  const auto solved = cablessail::engine::FitPolynomial(x, y, order, errors);
  if (!solved) {
    v.message = errors.empty() ? "fit failed" : errors.front().path + ": " + errors.front().message;
    if (verdict) *verdict = v;
    return fit;
  }
  fit.coefficients = solved->coefficients;
  fit.rmse = solved->rmse_fit;
  fit.r_squared = solved->r2;
  for (size_t i = 0; i < x.size(); ++i) {
    fit.max_abs_error =
        std::max(fit.max_abs_error, std::fabs(EvaluatePolynomial(fit.coefficients, x[i]) - y[i]));
  }
  v.converged = true;
  v.residual = fit.rmse;
  v.message = "least squares, Vandermonde on x scaled to [-1, 1], column-pivoting QR";
  if (verdict) *verdict = v;
  return fit;
}

FieldErrors BoomSweep::Validate() const {
  FieldErrors e;
  if (cable_change_m.size() != tension_n.size()) {
    e.push_back({"/tension_n", "must have as many entries as cable_change_m"});
  }
  if (!tip_deflection_m.empty() && tip_deflection_m.size() != tension_n.size()) {
    e.push_back({"/tip_deflection_m", "must be empty or have as many entries as tension_n"});
  }
  return e;
}

LoadFit FitLoadFromBoomSweep(const BoomSweep& sweep, double winch_radius_m, int order,
                             double cable_stretch_ratio) {
  LoadFit out;
  const FieldErrors e = sweep.Validate();
  if (!e.empty()) {
    out.verdict.message = e.front().path + " " + e.front().message;
    return out;
  }
  if (!(winch_radius_m > 0.0) || !std::isfinite(winch_radius_m)) {
    out.verdict.message = "winch radius must be > 0";
    return out;
  }
  std::vector<double> p(sweep.cable_change_m.size()), tl(sweep.tension_n.size());
  for (size_t i = 0; i < p.size(); ++i) {
    p[i] = sweep.cable_change_m[i] / winch_radius_m;
    tl[i] = sweep.tension_n[i] * winch_radius_m;
  }
  Verdict vt;
  out.torque = FitPolynomial(p, tl, order, &vt);
  if (!vt.converged) {
    out.verdict.message = "load torque fit: " + vt.message;
    return out;
  }
  out.load.torque_poly_nm = out.torque.coefficients;
  out.load.fitted_range =
      MotorLoad::Range{*std::min_element(p.begin(), p.end()), *std::max_element(p.begin(), p.end()),
                       "the boom statics sweep it was fitted on"};
  out.load.cable_stretch_ratio = cable_stretch_ratio;
  if (!sweep.tip_deflection_m.empty()) {
    Verdict vx;
    out.tip = FitPolynomial(tl, sweep.tip_deflection_m, order, &vx);
    if (!vx.converged) {
      out.verdict.message = "tip deflection fit: " + vx.message;
      return out;
    }
    out.load.tip_deflection_poly_m = out.tip.coefficients;
  }
  out.verdict.converged = true;
  out.verdict.residual = out.torque.rmse;
  out.verdict.message = "fitted";
  return out;
}

MotorLoad ThesisPolycarbonateLoad() {
  MotorLoad l;
  l.torque_poly_nm = {1.6679e-6, 0.2630, -0.0195, 0.0016, -1.1776e-4, 6.5142e-6, -1.7857e-7};
  l.tip_deflection_poly_m = {6.1969e-6, 0.8688, 0.1710, -0.2694, -0.0550, -0.1305, 0.0779};
  return l;
}

}  // namespace cablessail::engine::motor
