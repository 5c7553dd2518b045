// The root of a mission case on its curve (see mission_inversion.hpp): the local barycentric
// interpolants around the crossing, their a-posteriori agreement test, and Brent on the model.
#include "engine/sail/mission_inversion.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "engine/common/roots.hpp"

namespace cablessail::engine::mission::detail {
namespace {

// Nodes of the interpolant the root is solved on: degree 7, checked against the degree-6 one
// through one node fewer (mission.hpp, "Inversion").
constexpr size_t kInterpolationNodes = 8;
// The interpolated root is accepted when the two degrees agree to this fraction of the caller's
// tolerance: the difference estimates the interpolation error, and a tenth leaves the accepted
// root well inside the tolerance Brent on the model would have met.
constexpr double kInterpolationAcceptance = 0.1;
// Brent on the polynomial (cheap, no model call) runs to this fraction of the bracket: ~500 ulps
// of a bracket of O(1), the polynomial's root to rounding, far below any accepted estimate.
constexpr double kPolynomialRootTolerance = 1e-13;

struct EvalFailure {
  std::string message;
};

std::string LargestSolvableNote(const Inversion& inv, const CurveSamples& c) {
  std::ostringstream m;
  m << "largest solvable actuation " << *inv.largest_solvable
    << " (statics fails above it: " << c.fail_message << ")";
  return m.str();
}

// The Lagrange polynomial through nodes xs[lo, lo + n) in barycentric form (Berrut & Trefethen,
// SIAM Review 46, 2004): stable for the few unevenly spaced nodes it gets here.
class LocalInterpolant {
 public:
  LocalInterpolant(const std::vector<double>& xs, size_t lo, size_t n)
      : x_(xs.begin() + lo, xs.begin() + lo + n), w_(n, 1.0), lo_(lo) {
    for (size_t j = 0; j < n; ++j)
      for (size_t m = 0; m < n; ++m)
        if (m != j) w_[j] /= x_[j] - x_[m];
  }
  // The polynomial through (xs[lo + j], ys[lo + j]) at z.
  double operator()(const std::vector<double>& ys, double z) const {
    double num = 0.0, den = 0.0;
    for (size_t j = 0; j < x_.size(); ++j) {
      if (z == x_[j]) return ys[lo_ + j];
      const double t = w_[j] / (z - x_[j]);
      num += t * ys[lo_ + j];
      den += t;
    }
    return num / den;
  }

 private:
  std::vector<double> x_, w_;
  size_t lo_;
};

// The first crossing of torque = target in the curve's bracket [xs[k-1], xs[k]], solved on the
// local interpolants of the curve. Accepted when the degree-7 and degree-6 roots agree to a tenth
// of x_tol and the model resolves its root as finely: the root, the point at it and the verdict
// go into `out`. False otherwise (too few points, a curve that is not smooth there, a tolerance
// finer than the model's resolution), and the caller runs Brent.
bool InvertOnTheCurve(const CurveSamples& c, CurveLayout layout, size_t k, double target,
                      double x_tol, double model_resolution, Inversion& out) {
  const size_t n = kInterpolationNodes, count = c.xs.size();
  if (count < n) return false;
  auto window = [&](size_t nodes) {
    const size_t centred = k - 1 >= (nodes - 2) / 2 ? k - 1 - (nodes - 2) / 2 : 0;
    return std::min(centred, count - nodes);
  };
  auto root_of = [&](const LocalInterpolant& p) {
    const double span = c.xs[k] - c.xs[k - 1];
    return FindRootBrent([&](double x) { return p(c.torques, x) - target; }, c.xs[k - 1], c.xs[k],
                         c.torques[k - 1] - target, c.torques[k] - target,
                         kPolynomialRootTolerance * span);
  };
  const LocalInterpolant fine(c.xs, window(n), n), coarse(c.xs, window(n - 1), n - 1);
  const auto x_fine = root_of(fine), x_coarse = root_of(coarse);
  const double interpolation = std::abs(x_fine.x - x_coarse.x);
  const double accept_below = kInterpolationAcceptance * x_tol;
  if (!x_fine.converged || !x_coarse.converged || !(interpolation <= accept_below)) return false;
  // The two degrees agree on the curve's polynomial, not on the model: every curve point (and
  // every Brent evaluation) carries the statics' own error, solved to its residual tolerance from
  // a warm start, so the model's root is itself defined only to about model_resolution |x| (at
  // 4000 N and 1e-10: 4e-7 N; measured 2.5e-7 N, 0.25 of the default tolerance, between two
  // warm-start histories: SC, 825 m^2, 0.5 mm cable, 10 kN, margin 3). A curve root cannot be
  // claimed closer than that: the estimate is the larger of the two.
  const double model = model_resolution * std::abs(x_fine.x);
  const double estimate = std::max(interpolation, model);
  if (!(estimate <= accept_below)) return false;
  out.reachable = out.interpolated = true;
  out.x = x_fine.x;
  // The point's fields at the root by the same polynomial (the actuation is exact by
  // construction).
  std::vector<double> column(count);
  out.at_x.point = CurvePoint{};
  out.at_x.point.actuation = out.x;
  for (const auto& col : layout.subspan(1)) {
    for (size_t i = 0; i < count; ++i) column[i] = c.points[i].*col.field;
    out.at_x.point.*col.field = fine(column, out.x);
  }
  out.at_x.point.torque_nm = fine(c.torques, out.x);
  std::ostringstream m;
  m << "interpolated: degree-" << n - 1 << " polynomial through the " << n
    << " curve points around the crossing; its root is within " << interpolation
    << " of the degree-" << n - 2 << " one, the model's own resolution there " << model
    << " (accepted below " << accept_below << ")";
  out.verdict = {true, 0, std::abs(fine(c.torques, x_coarse.x) - target), m.str()};
  return true;
}

// Brent on the model in the curve's bracket [xs[k-1], xs[k]].
void InvertOnTheModel(const CurveSamples& c, const CaseEval& eval, size_t k, double target,
                      double x_tol, const std::string& note, Inversion& out) {
  Sample last;
  try {
    const auto root = FindRootBrent(
        [&](double x) {
          last = eval(x);
          if (!last.ok) throw EvalFailure{last.message};
          return last.point.torque_nm - target;
        },
        c.xs[k - 1], c.xs[k], c.torques[k - 1] - target, c.torques[k] - target, x_tol);
    out.verdict.converged = root.converged;
    out.verdict.iterations = root.evaluations;
    out.verdict.residual = std::abs(root.fx);
    out.verdict.message = root.message + note;
    out.reachable = root.converged;
    out.x = root.x;
    out.at_x = eval(root.x);  // cached shape: no new solve for pitch/yaw
  } catch (const EvalFailure& f) {
    out.verdict.converged = false;
    out.verdict.message = "statics failed during root finding: " + f.message + note;
  }
}

}  // namespace

Inversion Invert(const CurveSamples& c, CurveLayout layout, const CaseEval& eval, double target,
                 double x_tol, RootFinding method, double model_resolution) {
  Inversion out;
  out.points = c.points;
  out.max_torque = c.max_torque;
  out.x_at_max = c.x_at_max;
  out.largest_solvable = c.largest_solvable;
  out.at_x = c.first;
  if (c.xs.empty()) {
    out.verdict.converged = false;
    out.verdict.message = "unreachable: the statics fails at zero actuation: " + c.fail_message;
    return out;
  }
  if (target <= 0.0) {
    out.reachable = true;
    out.x = 0.0;
    out.verdict = {true, 0, 0.0, "no torque required"};
    return out;
  }
  if (c.torques.front() >= target) {
    // At zero actuation the sail is symmetric about the case's axis and its torque vanishes: the
    // curve holds round-off there. A requirement not above it cannot be told from zero.
    out.verdict.converged = false;
    std::ostringstream m;
    m << "unresolved: the required " << target << " N m is not above the torque at zero "
      << "actuation, " << c.torques.front()
      << " N m, which is round-off (it vanishes by symmetry): the requirement is below what the "
         "model resolves for this sail";
    out.verdict.message = m.str();
    return out;
  }
  size_t k = 1;
  while (k < c.torques.size() && c.torques[k] - target < 0.0) ++k;
  const std::string note = out.largest_solvable ? "; " + LargestSolvableNote(out, c) : "";
  if (k >= c.torques.size()) {
    out.verdict.converged = false;  // no actuation up to the limit gives the torque
    std::ostringstream m;
    m << "unreachable: largest torque " << out.max_torque << " N m at " << out.x_at_max
      << " is below the required " << target << " N m" << note;
    out.verdict.message = m.str();
    return out;
  }
  if (method == RootFinding::kAuto &&
      InvertOnTheCurve(c, layout, k, target, x_tol, model_resolution, out)) {
    out.verdict.message += note;
    return out;
  }
  InvertOnTheModel(c, eval, k, target, x_tol, note, out);
  return out;
}

}  // namespace cablessail::engine::mission::detail
