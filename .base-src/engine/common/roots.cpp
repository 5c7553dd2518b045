#include "engine/common/roots.hpp"

#include <cmath>
#include <limits>

namespace cablessail::engine {

RootResult FindRootBrent(const std::function<double(double)>& f, double a, double b, double fa,
                         double fb, double x_tolerance, int max_evaluations) {
  RootResult out;
  if (fa == 0.0 || fb == 0.0) {
    out.x = fa == 0.0 ? a : b;
    out.fx = 0.0;
    out.converged = true;
    out.message = "converged (root at a bracket end)";
    return out;
  }
  if ((fa > 0.0) == (fb > 0.0) || !std::isfinite(fa) || !std::isfinite(fb)) {
    out.x = std::abs(fa) < std::abs(fb) ? a : b;
    out.fx = std::abs(fa) < std::abs(fb) ? fa : fb;
    out.message = "not bracketed: f(a) and f(b) have the same sign";
    return out;
  }
  const double eps = std::numeric_limits<double>::epsilon();
  // b is the best estimate, c the contrapoint (f(b), f(c) of opposite sign), a the previous b.
  double c = a, fc = fa;
  double d = b - a, e = d;
  for (int it = 0; it <= max_evaluations; ++it) {
    if ((fb > 0.0) == (fc > 0.0)) {
      c = a;
      fc = fa;
      d = e = b - a;
    }
    if (std::abs(fc) < std::abs(fb)) {
      a = b;
      b = c;
      c = a;
      fa = fb;
      fb = fc;
      fc = fa;
    }
    const double tol = 2.0 * eps * std::abs(b) + 0.5 * x_tolerance;
    const double m = 0.5 * (c - b);
    if (std::abs(m) <= tol || fb == 0.0) {
      out.x = b;
      out.fx = fb;
      out.converged = true;
      out.message = "converged: bracket narrower than the tolerance";
      return out;
    }
    if (it == max_evaluations) break;
    if (std::abs(e) >= tol && std::abs(fa) > std::abs(fb)) {
      const double s = fb / fa;
      double p, q;
      if (a == c) {  // secant
        p = 2.0 * m * s;
        q = 1.0 - s;
      } else {  // inverse quadratic interpolation
        const double qa = fa / fc, r = fb / fc;
        p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
        q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
      }
      if (p > 0.0) q = -q;
      p = std::abs(p);
      if (2.0 * p < std::min(3.0 * m * q - std::abs(tol * q), std::abs(e * q))) {
        e = d;
        d = p / q;
      } else {
        d = e = m;
      }
    } else {
      d = e = m;
    }
    a = b;
    fa = fb;
    b += std::abs(d) > tol ? d : (m > 0.0 ? tol : -tol);
    fb = f(b);
    ++out.evaluations;
    if (!std::isfinite(fb)) {
      out.x = a;
      out.fx = fa;
      out.message = "f returned a non-finite value";
      return out;
    }
  }
  out.x = b;
  out.fx = fb;
  out.message = "did not converge within " + std::to_string(max_evaluations) + " evaluations";
  return out;
}

RootResult FindRootIllinois(const std::function<double(double)>& f, double a, double b, double fa,
                            double fb, int max_iterations,
                            const std::function<bool(double, double, double, double)>& done) {
  RootResult out;
  out.x = b;
  out.fx = fb;
  int side = 0;  // which end was kept last: -1 a moved, +1 b moved
  for (int it = 0; it < max_iterations; ++it) {
    double x = (fa == fb) ? 0.5 * (a + b) : b - fb * (b - a) / (fb - fa);
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    const double fx = f(x);
    ++out.evaluations;
    out.x = x;
    out.fx = fx;
    if ((fx < 0.0) == (fa < 0.0)) {
      a = x;
      fa = fx;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = x;
      fb = fx;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
    if (done(x, fx, a, b)) {
      out.converged = true;
      out.message = "converged";
      return out;
    }
  }
  out.message = "did not converge within " + std::to_string(max_iterations) + " evaluations";
  return out;
}

}  // namespace cablessail::engine
