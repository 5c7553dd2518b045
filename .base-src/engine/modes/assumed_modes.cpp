#include "engine/modes/assumed_modes.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

namespace cablessail::engine::modes {

namespace {

constexpr double kPi = std::numbers::pi;

// Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
void GaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(n, 0.0);
  w.assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1) p0 = 1.0;
      dp = n * (z * p1 - p0) / (z * z - 1.0);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = z;
    w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

// Free response of e'' + 2ζω e' + ω² e = 0 from (e0, v0) after time t.
void ModeResponse(double omega, double zeta, double e0, double v0, double t, double& e, double& v) {
  if (zeta < 1.0 - 1e-9) {
    const double s = zeta * omega, wd = omega * std::sqrt(1.0 - zeta * zeta);
    const double decay = std::exp(-s * t), c = std::cos(wd * t), sn = std::sin(wd * t);
    e = decay * (e0 * c + (v0 + s * e0) / wd * sn);
    v = decay * (v0 * c - (omega * omega * e0 + s * v0) / wd * sn);
  } else if (zeta <= 1.0 + 1e-9) {
    const double decay = std::exp(-omega * t), k = v0 + omega * e0;
    e = decay * (e0 + k * t);
    v = decay * (v0 - omega * k * t);
  } else {
    const double root = std::sqrt(zeta * zeta - 1.0);
    const double r1 = -omega / (zeta + root), r2 = -omega * (zeta + root);
    const double a = (v0 - r2 * e0) / (r1 - r2), b = e0 - a;
    const double x1 = std::exp(r1 * t), x2 = std::exp(r2 * t);
    e = a * x1 + b * x2;
    v = r1 * a * x1 + r2 * b * x2;
  }
}

}  // namespace

FieldErrors BeamSpec::Validate() const {
  FieldErrors errors;
  if (!std::isfinite(length_m) || length_m <= 0.0) errors.push_back({"/length_m", "must be > 0"});
  if (!std::isfinite(bending_stiffness_nm2) || bending_stiffness_nm2 <= 0.0)
    errors.push_back({"/bending_stiffness_nm2", "must be > 0"});
  if (!std::isfinite(mass_per_length_kg_m) || mass_per_length_kg_m <= 0.0)
    errors.push_back({"/mass_per_length_kg_m", "must be > 0"});
  return errors;
}

FieldErrors TransientSpec::Validate() const {
  FieldErrors errors;
  if (!std::isfinite(duration_s) || duration_s <= 0.0)
    errors.push_back({"/duration_s", "must be > 0"});
  if (output_samples < 2) errors.push_back({"/output_samples", "must be >= 2"});
  if (points_per_period < 4) errors.push_back({"/points_per_period", "must be >= 4"});
  if (max_steps < 10) errors.push_back({"/max_steps", "must be >= 10"});
  return errors;
}

std::vector<double> CantileverBetaL(int n) {
  std::vector<double> roots;
  for (int i = 1; i <= n; ++i) {
    // g(z) = cos z + 1/cosh z has the roots of 1 + cos z cosh z and stays O(1).
    double z = i == 1 ? 1.875 : (2.0 * i - 1.0) * kPi / 2.0;
    for (int it = 0; it < 100; ++it) {
      const double ch = std::cosh(z);
      const double g = std::cos(z) + 1.0 / ch;
      const double dg = -std::sin(z) - std::sinh(z) / (ch * ch);
      const double dz = g / dg;
      z -= dz;
      if (std::abs(dz) < 1e-15 * z) break;
    }
    roots.push_back(z);
  }
  return roots;
}

ShapeValue CantileverShape(double beta_l, double length_m, double x_m) {
  const double beta = beta_l / length_m;
  const double sh = std::sinh(beta_l), s = std::sin(beta_l), c = std::cos(beta_l);
  const double sigma = (std::cosh(beta_l) + c) / (sh + s);
  const double one_minus = (s - c - std::exp(-beta_l)) / (sh + s);  // 1 − σ without cancellation
  const double one_plus = 2.0 - one_minus;
  auto parts = [&](double z, double& a, double& b) {
    const double grow = one_minus * std::exp(z), fall = one_plus * std::exp(-z);
    a = 0.5 * (grow + fall);  // cosh z − σ sinh z
    b = 0.5 * (grow - fall);  // sinh z − σ cosh z
  };
  double a_tip, b_tip;
  parts(beta_l, a_tip, b_tip);
  const double tip = a_tip - c + sigma * s;  // φ(L) = ±2
  const double z = beta * x_m;
  double a, b;
  parts(z, a, b);
  const double cz = std::cos(z), sz = std::sin(z);
  return {(a - cz + sigma * sz) / tip, beta * (b + sz + sigma * cz) / tip,
          beta * beta * (a + cz - sigma * sz) / tip};
}

ModalModel BuildModalModel(const BeamSpec& beam, int n, const DampingSpec& damping,
                           int quadrature_points) {
  ModalModel m;
  m.modes = n;
  const auto roots = CantileverBetaL(n);
  m.beta_l = Eigen::Map<const Eigen::VectorXd>(roots.data(), n);
  m.mass = Eigen::MatrixXd::Zero(n, n);
  m.stiffness = Eigen::MatrixXd::Zero(n, n);
  std::vector<double> gx, gw;
  GaussLegendre(quadrature_points, gx, gw);
  const int panels = 2 * n + 2;
  const double h = beam.length_m / panels;
  Eigen::VectorXd psi(n), dd(n);
  for (int p = 0; p < panels; ++p) {
    for (int k = 0; k < quadrature_points; ++k) {
      const double x = h * (p + 0.5 * (gx[k] + 1.0));
      const double w = 0.5 * h * gw[k];
      for (int i = 0; i < n; ++i) {
        const auto s = CantileverShape(roots[i], beam.length_m, x);
        psi[i] = s.psi;
        dd[i] = s.ddpsi;
      }
      m.mass.noalias() += (w * beam.mass_per_length_kg_m) * psi * psi.transpose();
      m.stiffness.noalias() += (w * beam.bending_stiffness_nm2) * dd * dd.transpose();
    }
  }
  m.tip_shape.resize(n);
  m.tip_slope.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto s = CantileverShape(roots[i], beam.length_m, beam.length_m);
    m.tip_shape[i] = s.psi;
    m.tip_slope[i] = s.dpsi;
  }
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(m.stiffness, m.mass);
  m.frequencies_rad_s = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  m.modes_m_orthonormal = solver.eigenvectors();
  m.damping_ratios.resize(n);
  if (damping.model == DampingModel::kScaledIdentity) {
    const Eigen::MatrixXd c =
        damping.coefficient * m.modes_m_orthonormal.transpose() * m.modes_m_orthonormal;
    double off = 0.0, diag = 0.0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i == j) {
          diag = std::max(diag, std::abs(c(i, i)));
        } else {
          off = std::max(off, std::abs(c(i, j)));
        }
      }
      m.damping_ratios[i] = c(i, i) / (2.0 * m.frequencies_rad_s[i]);
    }
    m.non_classical_damping = diag > 0.0 ? off / diag : 0.0;
  } else {
    for (int i = 0; i < n; ++i)
      m.damping_ratios[i] = damping.ratios.size() == 1 ? damping.ratios[0] : damping.ratios.at(i);
  }
  return m;
}

Eigen::VectorXd GeneralizedForce(const ModalModel& model, TendonLoad load, double tension_n,
                                 double cable_radius_m) {
  if (load == TendonLoad::kTipMoment) return tension_n * cable_radius_m * model.tip_slope;
  return tension_n * model.tip_shape;
}

double StaticTipDeflection(const ModalModel& model, const Eigen::VectorXd& force) {
  // K⁻¹ = V diag(1/ω²) Vᵀ.
  const Eigen::VectorXd g = model.modes_m_orthonormal.transpose() * force;
  const Eigen::VectorXd w = model.modes_m_orthonormal.transpose() * model.tip_shape;
  double u = 0.0;
  for (int i = 0; i < model.modes; ++i)
    u += w[i] * g[i] / (model.frequencies_rad_s[i] * model.frequencies_rad_s[i]);
  return u;
}

LogLineFit FitUpperLogLine(const std::vector<double>& t, const std::vector<double>& y) {
  LogLineFit fit;
  const size_t n = t.size();
  fit.points = static_cast<int>(n);
  if (n < 2 || t.front() == t.back()) {
    fit.message = "fewer than 2 points (at distinct times) on this side of the equilibrium";
    return fit;
  }
  // Centred sums keep the O(1) objective well conditioned.
  double tm = 0.0, ym = 0.0;
  for (size_t i = 0; i < n; ++i) {
    tm += t[i];
    ym += y[i];
  }
  tm /= n;
  ym /= n;
  double st = 0.0, stt = 0.0, sy = 0.0, sty = 0.0, syy = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double a = t[i] - tm, b = y[i] - ym;
    st += a;
    stt += a * a;
    sy += b;
    sty += a * b;
    syy += b * b;
  }
  const double N = static_cast<double>(n);
  // Upper convex hull (t ascending): the feasible lines are those above it.
  std::vector<size_t> hull;
  for (size_t i = 0; i < n; ++i) {
    while (hull.size() >= 2) {
      const size_t a = hull[hull.size() - 2], b = hull.back();
      const double cross = (t[b] - t[a]) * (y[i] - y[a]) - (y[b] - y[a]) * (t[i] - t[a]);
      if (cross >= 0.0) {
        hull.pop_back();  // b lies on or below the chord a-i
      } else {
        break;
      }
    }
    if (!hull.empty() && t[hull.back()] == t[i]) {
      if (y[i] > y[hull.back()]) hull.back() = i;
      continue;
    }
    hull.push_back(i);
  }
  auto slope = [&](size_t a, size_t b) { return (y[b] - y[a]) / (t[b] - t[a]); };
  double best = std::numeric_limits<double>::infinity(), best_a = 0.0, best_s = 0.0;
  for (size_t h = 0; h < hull.size(); ++h) {
    const size_t v = hull[h];
    const double s_hi = h == 0 ? std::numeric_limits<double>::infinity() : slope(hull[h - 1], v);
    const double s_lo =
        h + 1 == hull.size() ? -std::numeric_limits<double>::infinity() : slope(v, hull[h + 1]);
    const double tv = t[v] - tm, yv = y[v] - ym;
    const double den = stt - 2.0 * tv * st + N * tv * tv;
    const double num = sty - yv * st - tv * sy + N * tv * yv;
    double s = den > 0.0 ? num / den : 0.0;
    s = std::clamp(s, s_lo, s_hi);
    const double a = yv - s * tv;  // centred intercept
    const double obj =
        N * a * a + s * s * stt + syy + 2.0 * a * s * st - 2.0 * a * sy - 2.0 * s * sty;
    if (obj < best) {
      best = obj;
      best_a = a;
      best_s = s;
    }
  }
  fit.valid = true;
  fit.log_b = best_a + ym - best_s * tm;
  fit.c = -best_s;
  fit.b = std::exp(fit.log_b);
  fit.rms_residual = std::sqrt(std::max(best, 0.0) / N);
  std::ostringstream m;
  m << n << " points, " << hull.size() << " on the upper hull";
  fit.message = m.str();
  return fit;
}

namespace {

// The step response in the decoupled modes: e_i(0) = e0_i, ė_i(0) = 0, y = u_eq + Σ w_i e_i.
struct StepResponse {
  int n = 0;
  Eigen::VectorXd w, e0;
  const double* omega = nullptr;
  const double* zeta = nullptr;
  double ueq = 0.0;

  // Exact tip deflection at any t (closed form).
  double TipAt(double t) const {
    double y = ueq;
    for (int i = 0; i < n; ++i) {
      double ei, vi;
      ModeResponse(omega[i], zeta[i], e0[i], 0.0, t, ei, vi);
      y += w[i] * ei;
    }
    return y;
  }
};

// The fine grid for the peaks and the envelope, with log|y − u_eq| per sample (−inf at u_eq)
// and the samples above (up) and below (lo) the equilibrium.
struct FineGrid {
  int steps = 0;
  double h = 0.0;
  std::vector<double> y, log_dev, up_t, up_y, lo_t, lo_y;
};

void PropagateFineGrid(const StepResponse& s, FineGrid& g, const ProgressCallback& progress) {
  const int n = s.n, N = g.steps;
  std::vector<double> p11(n), p12(n), p21(n), p22(n), e(s.e0.data(), s.e0.data() + n), v(n, 0.0);
  for (int i = 0; i < n; ++i) {
    ModeResponse(s.omega[i], s.zeta[i], 1.0, 0.0, g.h, p11[i], p21[i]);
    ModeResponse(s.omega[i], s.zeta[i], 0.0, 1.0, g.h, p12[i], p22[i]);
  }
  g.y.resize(N + 1);
  g.log_dev.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    double y = s.ueq;
    for (int i = 0; i < n; ++i) y += s.w[i] * e[i];
    g.y[k] = y;
    const double t = k * g.h, d = y - s.ueq;
    g.log_dev[k] = d != 0.0 ? std::log(std::abs(d)) : -std::numeric_limits<double>::infinity();
    if (d > 0.0) {
      g.up_t.push_back(t);
      g.up_y.push_back(g.log_dev[k]);
    } else if (d < 0.0) {
      g.lo_t.push_back(t);
      g.lo_y.push_back(g.log_dev[k]);
    }
    for (int i = 0; i < n; ++i) {
      const double en = p11[i] * e[i] + p12[i] * v[i];
      v[i] = p21[i] * e[i] + p22[i] * v[i];
      e[i] = en;
    }
    if (progress && (k & 0xFFFF) == 0xFFFF && !progress(0.9 * k / N)) throw Cancelled{};
  }
}

void FitEnvelope(const FineGrid& g, Envelope& env) {
  env.upper = FitUpperLogLine(g.up_t, g.up_y);
  env.lower = FitUpperLogLine(g.lo_t, g.lo_y);
  env.valid = env.upper.valid || env.lower.valid;
  if (env.upper.valid && env.lower.valid) {
    env.b = std::max(env.upper.b, env.lower.b);
    env.c = std::min(env.upper.c, env.lower.c);
  } else if (env.valid) {
    const auto& one = env.upper.valid ? env.upper : env.lower;
    env.b = one.b;
    env.c = one.c;
  }
}

// Points (t, log(±(y − u_eq))) where the exact response rises above one side's line: the local
// maxima of ±(y − u_eq)·e^(c t) on the grid within 5 % of the line, refined by golden-section
// search on the exact response.
std::vector<std::pair<double, double>> PointsAboveLine(const StepResponse& s, const FineGrid& g,
                                                       const LogLineFit& fit, double sign) {
  const int N = g.steps;
  const double h = g.h, ueq = s.ueq;
  auto g_log = [&](double t, double y) {
    const double d = sign * (y - ueq);
    return d > 0.0 ? std::log(d) + fit.c * t - fit.log_b : -std::numeric_limits<double>::infinity();
  };
  // The same on the fine samples, from the precomputed logs.
  auto g_fine = [&](int k) {
    return sign * (g.y[k] - ueq) > 0.0 ? g.log_dev[k] + fit.c * (k * h) - fit.log_b
                                       : -std::numeric_limits<double>::infinity();
  };
  const double near = std::log(0.95);
  std::vector<std::pair<double, double>> add;
  for (int k = 1; k < N; ++k) {
    const double gk = g_fine(k);
    if (gk < near) continue;
    if (gk < g_fine(k - 1) || gk < g_fine(k + 1)) continue;
    double lo = (k - 1) * h, hi = (k + 1) * h;
    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
    double f1 = g_log(x1, s.TipAt(x1)), f2 = g_log(x2, s.TipAt(x2));
    for (int it = 0; it < 40; ++it) {
      if (f1 > f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - gr * (hi - lo);
        f1 = g_log(x1, s.TipAt(x1));
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + gr * (hi - lo);
        f2 = g_log(x2, s.TipAt(x2));
      }
    }
    const double tx = f1 > f2 ? x1 : x2;
    if (std::max(f1, f2) > 1e-12) add.push_back({tx, std::log(sign * (s.TipAt(tx) - ueq))});
  }
  return add;
}

// Merges the points `add` into the time-sorted data (ts, ys).
void MergePoints(std::vector<std::pair<double, double>> add, std::vector<double>& ts,
                 std::vector<double>& ys) {
  std::vector<std::pair<double, double>> all;
  all.reserve(ts.size() + add.size());
  for (size_t i = 0; i < ts.size(); ++i) all.push_back({ts[i], ys[i]});
  std::sort(add.begin(), add.end());
  const auto mid = static_cast<std::ptrdiff_t>(all.size());
  all.insert(all.end(), add.begin(), add.end());
  std::inplace_merge(all.begin(), all.begin() + mid, all.end());
  ts.resize(all.size());
  ys.resize(all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    ts[i] = all[i].first;
    ys[i] = all[i].second;
  }
}

// Eq 3.12 constrains the line at every t, but the fine samples only see the response at the
// grid: between samples it can rise above the line (just after each peak, where the response
// is tangent to its true envelope). Points above each side's line are added to the data and
// the envelope refitted, until none lies above it. Returns whether one was still left.
bool FitEnvelopeOnExactResponse(const StepResponse& s, FineGrid& g, Envelope& env) {
  FitEnvelope(g, env);
  bool violation_left = false;
  for (int round = 0; round < 8 && env.valid; ++round) {
    violation_left = false;
    for (int side = 0; side < 2; ++side) {
      const LogLineFit& fit = side == 0 ? env.upper : env.lower;
      if (!fit.valid) continue;
      auto add = PointsAboveLine(s, g, fit, side == 0 ? 1.0 : -1.0);
      if (add.empty()) continue;
      violation_left = true;
      MergePoints(std::move(add), side == 0 ? g.up_t : g.lo_t, side == 0 ? g.up_y : g.lo_y);
    }
    if (!violation_left) break;
    FitEnvelope(g, env);
  }
  if (env.upper.valid && env.lower.valid) {
    env.message = "both sides fitted; combined envelope takes the larger b and the smaller c";
  } else if (env.valid) {
    env.message = std::string("only the ") + (env.upper.valid ? "upper" : "lower") +
                  " side leaves the equilibrium (no overshoot to the other side: overdamped or "
                  "too short); envelope from that side";
  } else {
    env.message = "the response never leaves the equilibrium: no envelope";
  }
  return violation_left;
}

// Every local extremum of the fine series must lie inside u_eq ± b e^(−ct).
void CheckPeaks(const FineGrid& g, double ueq, bool violation_left, TransientResult& r) {
  const auto& env = r.envelope;
  std::vector<int> extrema;
  for (int k = 1; k < g.steps; ++k) {
    const double a = g.y[k] - g.y[k - 1], b = g.y[k + 1] - g.y[k];
    if (a * b > 0.0 || (a == 0.0 && b == 0.0)) continue;
    extrema.push_back(k);
  }
  r.peaks = static_cast<int>(extrema.size());
  double worst = std::numeric_limits<double>::infinity();
  bool bounded = env.valid && !violation_left;
  for (size_t p = 0; p < extrema.size() && env.valid; ++p) {
    const int k = extrema[p];
    const double dev = std::abs(g.y[k] - ueq);
    const double margin = env.b * std::exp(-env.c * (k * g.h)) - dev;
    worst = std::min(worst, margin);
    if (margin < -1e-9 * dev) bounded = false;
  }
  r.envelope_bounds_every_peak = bounded;
  r.worst_peak_margin_m = std::isfinite(worst) ? worst : 0.0;
}

}  // namespace

TransientResult SimulateStep(const ModalModel& model, const Eigen::VectorXd& force,
                             const TransientSpec& spec, const ProgressCallback& progress) {
  TransientResult r;
  StepResponse s;
  s.n = model.modes;
  const Eigen::VectorXd g = model.modes_m_orthonormal.transpose() * force;
  s.w = model.modes_m_orthonormal.transpose() * model.tip_shape;
  s.e0.resize(s.n);
  for (int i = 0; i < s.n; ++i)
    s.e0[i] = -g[i] / (model.frequencies_rad_s[i] * model.frequencies_rad_s[i]);
  r.equilibrium_m = -s.w.dot(s.e0);
  s.ueq = r.equilibrium_m;
  s.omega = model.frequencies_rad_s.data();
  s.zeta = model.damping_ratios.data();

  // Output series: exact closed form at the output times.
  r.time_s.resize(spec.output_samples);
  r.tip_m.resize(spec.output_samples);
  for (int j = 0; j < spec.output_samples; ++j) {
    const double t = spec.duration_s * j / (spec.output_samples - 1);
    r.time_s[j] = t;
    r.tip_m[j] = s.TipAt(t);
  }

  // Fine grid for the peaks and the envelope: exact 2x2 transition per mode.
  const double omega_max = model.frequencies_rad_s.maxCoeff();
  const double h0 = 2.0 * kPi / omega_max / spec.points_per_period;
  double steps = std::ceil(spec.duration_s / h0);
  if (steps > spec.max_steps) {
    steps = spec.max_steps;
    r.fine_grid_capped = true;
  }
  FineGrid fine;
  fine.steps = static_cast<int>(std::max(steps, 1.0));
  fine.h = spec.duration_s / fine.steps;
  r.fine_steps = fine.steps;
  r.fine_step_s = fine.h;
  PropagateFineGrid(s, fine, progress);
  const bool violation_left = FitEnvelopeOnExactResponse(s, fine, r.envelope);
  CheckPeaks(fine, s.ueq, violation_left, r);

  std::ostringstream m;
  m << "exact modal propagation, " << fine.steps << " steps of " << fine.h << " s";
  if (r.fine_grid_capped) m << " (capped: fastest mode under-resolved for peak detection)";
  r.verdict = {true, fine.steps, 0.0, m.str()};
  if (progress && !progress(1.0)) throw Cancelled{};
  return r;
}

}  // namespace cablessail::engine::modes
