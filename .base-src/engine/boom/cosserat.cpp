// Cosserat rod with tendon loads (after Rucker & Webster, IEEE T-RO 27(6) 2011, Eqs. 11-17),
// written for the rod and its tendons together.
//
// Kirchhoff rod: inextensible, unshearable (v = e3), body curvature u (1/m), straight when
// unloaded, p' = R e3, R' = R [u]^, internal moment m = R K u, K = diag(E Ixx, E Iyy, G J).
// Tendon k (frictionless, tension tau_k, terminated at the tip, continuously routed as in Rucker &
// Webster) runs along p_k = p + R r_k(s), unit tangent t_k = R (e3 + u x r_k + r_k') / |...|.
// Cut rod and tendons together at s: the total force N = n + sum tau_k t_k and the total moment
// about p(s), M = m + sum (R r_k) x tau_k t_k, only see the external loads distal to s:
//   N(s) = F + int_s^L f ds = F + rho A g (L - s)            (closed form),
//   M' = -p' x N,   M(L) = M_tip                            (F, M_tip fixed in the base frame).
// At each s the curvature follows from the algebraic (3x3, positive definite Jacobian) equation
//   K u + sum_k tau_k r_k x t^_k(u) = R^T M,   t^_k = (e3 + u x r_k + r_k') / |e3 + u x r_k +
//   r_k'|,
// which is Rucker & Webster's tendon coupling solved for u instead of u'. Without external loads
// M = 0 everywhere and one integration solves the problem; otherwise the root moment M(0) is found
// by shooting (Newton on M(L) - M_tip with finite-difference Jacobian, line search and load
// continuation). Integration: classical RK4 on (p, q, M, twist) with a step that lands on every
// disk; q the unit quaternion of R, renormalised each step.
#include <Eigen/LU>
#include <cmath>
#include <string>

#include "engine/boom/statics_detail.hpp"

namespace cablessail::engine::boom::detail {

namespace {

struct RodState {
  Vec3 p = Vec3::Zero();
  Eigen::Vector4d q = Eigen::Vector4d(1, 0, 0, 0);  // w, x, y, z
  Vec3 M = Vec3::Zero();
  double twist = 0.0;
  double turning = 0.0;
};

Mat3 QuatToR(const Eigen::Vector4d& q) {
  return Eigen::Quaterniond(q(0), q(1), q(2), q(3)).toRotationMatrix();
}

class CosseratProblem {
 public:
  CosseratProblem(const BoomSpec& boom, const StaticsLoad& load, const StaticsOptions& options)
      : L_(boom.length_m),
        rc_(boom.cable_radius_m),
        n_disks_(boom.disk_count),
        K_(BendTwistStiffness(boom)),
        tendons_(PrepareTendons(load, boom.length_m)),
        F_(load.tip_force_n),
        Mtip_(load.tip_moment_nm),
        w_(WeightPerLength(boom, load)),
        scale_(MomentScale(boom, load)) {
    steps_per_disk_ = std::max(1, (options.cosserat_steps + n_disks_ - 1) / n_disks_);
    steps_ = steps_per_disk_ * n_disks_;
    h_ = L_ / steps_;
  }

  double scale() const { return scale_; }
  Vec3 tip_moment() const { return Mtip_; }
  const std::vector<Tendon>& tendons() const { return tendons_; }
  bool has_external() const {
    return F_.squaredNorm() > 0.0 || Mtip_.squaredNorm() > 0.0 || w_.squaredNorm() > 0.0;
  }
  // Straight-boom estimate of the root moment.
  Vec3 StraightRootMoment(double lambda) const {
    const Vec3 e3(0, 0, 1);
    return lambda * (Mtip_ + (L_ * e3).cross(F_) + (0.5 * L_ * L_ * e3).cross(w_));
  }

  // Solves K u + sum tau r x t^(u) = mu for u (starting at u_guess_). False if it fails.
  bool SolveCurvature(const Vec3& mu, double s, double lambda, Vec3& u) {
    u = u_guess_;
    const double tol = 1e-14 * scale_ + 1e-300;
    for (int it = 0; it < 50; ++it) {
      Vec3 g = K_.cwiseProduct(u) - mu;
      Mat3 J = K_.asDiagonal();
      for (const auto& t : tendons_) {
        const double tau = lambda * t.tension_n;
        if (tau == 0.0) continue;
        const Vec3 r = HoleLocal(t, rc_, s);
        const Vec3 a = Vec3(0, 0, 1) + u.cross(r) + HoleLocalRate(t, rc_, s);
        const double an = a.norm();
        if (!(an > 1e-9)) return false;
        const Vec3 th = a / an;
        g += tau * r.cross(th);
        const Mat3 Rh = Hat(r);
        const Mat3 P = (Mat3::Identity() - th * th.transpose()) / an;
        J -= tau * Rh * P * Rh;
      }
      if (g.lpNorm<Eigen::Infinity>() <= tol) {
        u_guess_ = u;
        return true;
      }
      Vec3 du = -J.partialPivLu().solve(g);
      // Keep the tendon path away from degeneracy (|u x r| < 1): limit the step.
      const double limit = 0.5 / std::max(rc_, 1e-12);
      const double dn = du.norm();
      if (dn > limit) du *= limit / dn;
      u += du;
      if (!u.allFinite()) return false;
    }
    return false;
  }

  struct Deriv {
    Vec3 dp;
    Eigen::Vector4d dq;
    Vec3 dM;
    double dtwist, dturn;
  };

  bool Derivative(const RodState& y, double s, double lambda, Deriv& d) {
    const Mat3 R = QuatToR(y.q);
    Vec3 u;
    if (!SolveCurvature(R.transpose() * y.M, s, lambda, u)) return false;
    d.dp = R.col(2);
    // q' = 1/2 q (x) (0, u)
    const Eigen::Vector4d& q = y.q;
    d.dq << -q(1) * u(0) - q(2) * u(1) - q(3) * u(2), q(0) * u(0) + q(2) * u(2) - q(3) * u(1),
        q(0) * u(1) + q(3) * u(0) - q(1) * u(2), q(0) * u(2) + q(1) * u(1) - q(2) * u(0);
    d.dq *= 0.5;
    const Vec3 N = lambda * (F_ + w_ * (L_ - s));
    d.dM = -d.dp.cross(N);
    d.dtwist = u.z();
    d.dturn = std::hypot(u.x(), u.y());
    return true;
  }

  // Integrates from the root with M(0) = M0. Fills disk frames if asked. False on failure.
  bool Integrate(const Vec3& M0, double lambda, RodState& tip, std::vector<Frame>* disks,
                 std::vector<Vec3>* samples) {
    RodState y;
    y.M = M0;
    u_guess_.setZero();
    if (disks) {
      disks->assign(n_disks_ + 1, Frame{});
    }
    if (samples) {
      samples->clear();
      samples->push_back(y.p);
    }
    Deriv k1, k2, k3, k4;
    auto add = [](const RodState& a, const Deriv& d, double h) {
      RodState b;
      b.p = a.p + h * d.dp;
      b.q = a.q + h * d.dq;
      b.M = a.M + h * d.dM;
      b.twist = a.twist + h * d.dtwist;
      b.turning = a.turning + h * d.dturn;
      return b;
    };
    for (int i = 0; i < steps_; ++i) {
      const double s = i * h_;
      if (!Derivative(y, s, lambda, k1)) return false;
      if (!Derivative(add(y, k1, 0.5 * h_), s + 0.5 * h_, lambda, k2)) return false;
      if (!Derivative(add(y, k2, 0.5 * h_), s + 0.5 * h_, lambda, k3)) return false;
      if (!Derivative(add(y, k3, h_), s + h_, lambda, k4)) return false;
      const double c = h_ / 6.0;
      y.p += c * (k1.dp + 2.0 * k2.dp + 2.0 * k3.dp + k4.dp);
      y.q += c * (k1.dq + 2.0 * k2.dq + 2.0 * k3.dq + k4.dq);
      y.q.normalize();
      y.M += c * (k1.dM + 2.0 * k2.dM + 2.0 * k3.dM + k4.dM);
      y.twist += c * (k1.dtwist + 2.0 * k2.dtwist + 2.0 * k3.dtwist + k4.dtwist);
      y.turning += c * (k1.dturn + 2.0 * k2.dturn + 2.0 * k3.dturn + k4.dturn);
      if (!y.p.allFinite() || !y.q.allFinite() || !y.M.allFinite()) return false;
      if (samples) samples->push_back(y.p);
      if (disks && (i + 1) % steps_per_disk_ == 0)
        (*disks)[(i + 1) / steps_per_disk_] = Frame{QuatToR(y.q), y.p};
    }
    tip = y;
    return true;
  }

 private:
  double L_, rc_;
  int n_disks_;
  Vec3 K_;
  std::vector<Tendon> tendons_;
  Vec3 F_, Mtip_, w_;
  double scale_;
  int steps_per_disk_ = 1, steps_ = 1;
  double h_ = 0.0;
  Vec3 u_guess_ = Vec3::Zero();
};

// Newton shooting on M0 at load factor lambda.
bool Shoot(CosseratProblem& P, Vec3& M0, double lambda, double tol, int max_iterations,
           int& iterations, double& norm) {
  RodState tip;
  auto residual = [&](const Vec3& m0, Vec3& r) {
    if (!P.Integrate(m0, lambda, tip, nullptr, nullptr)) return false;
    r = tip.M - lambda * P.tip_moment();
    return true;
  };
  Vec3 r;
  if (!residual(M0, r)) return false;
  for (int it = 0;; ++it) {
    norm = r.lpNorm<Eigen::Infinity>();
    if (norm <= tol) return true;
    if (it >= max_iterations) return false;
    ++iterations;
    Mat3 J;
    for (int c = 0; c < 3; ++c) {
      Vec3 mp = M0;
      const double h = 1e-7 * std::max(std::abs(M0(c)), P.scale());
      mp(c) += h;
      Vec3 rp;
      if (!residual(mp, rp)) return false;
      J.col(c) = (rp - r) / h;
    }
    const Vec3 dM = -J.partialPivLu().solve(r);
    if (!dM.allFinite()) return false;
    double alpha = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 30; ++ls, alpha *= 0.5) {
      Vec3 rt;
      const Vec3 mt = M0 + alpha * dM;
      if (residual(mt, rt) &&
          (rt.norm() < (1.0 - 1e-4 * alpha) * r.norm() || rt.lpNorm<Eigen::Infinity>() <= tol)) {
        M0 = mt;
        r = rt;
        accepted = true;
        break;
      }
    }
    if (!accepted) return false;
  }
}

}  // namespace

StaticsResult SolveCosserat(const BoomSpec& boom, const StaticsLoad& load,
                            const StaticsOptions& options, const StaticsResult* warm_start) {
  CosseratProblem P(boom, load, options);
  StaticsResult result;
  result.model = StaticsModel::kCosserat;
  const double scale = P.scale();
  const double tol = options.residual_tolerance * scale;
  Vec3 M0 = Vec3::Zero();
  int iterations = 0;
  double norm = 0.0;
  bool ok = true;
  std::string how = "converged (tendon loads only: M = 0, one integration, no shooting)";
  if (P.has_external()) {
    how = "converged";
    M0 = P.StraightRootMoment(1.0);
    if (warm_start && warm_start->solver_state.size() == 3 &&
        warm_start->solver_state.allFinite()) {
      M0 = warm_start->solver_state;
      how = "converged (warm start)";
    }
    Vec3 m_full = M0;
    ok = Shoot(P, m_full, 1.0, tol, options.max_iterations, iterations, norm);
    if (ok) {
      M0 = m_full;
    } else {
      M0.setZero();
      const double lambda =
          detail::ContinueLoad(tol, scale, [&](double from, double target, double t) {
            // Predictor: scale the previous root moment with the load.
            Vec3 m_try = from > 0.0 ? Vec3(M0 * (target / from)) : P.StraightRootMoment(target);
            if (!Shoot(P, m_try, target, t, options.max_iterations, iterations, norm)) return false;
            M0 = m_try;
            return true;
          });
      ok = lambda >= 1.0;
      how = ok ? "converged (load continuation)"
               : "did not converge: shooting stalled at " + std::to_string(lambda * 100.0) +
                     " % of the load";
    }
  }
  std::vector<Frame> disks;
  RodState tip;
  bool integrated = P.Integrate(M0, 1.0, tip, &disks, &result.backbone_m);
  if (!integrated) {
    ok = false;
    how = "did not converge: the rod equations could not be integrated (tendon path degenerate)";
    M0.setZero();
    // Report the straight boom, marked as failed.
    disks.assign(boom.disk_count + 1, Frame{});
    for (int i = 0; i <= boom.disk_count; ++i)
      disks[i].p = Vec3(0, 0, boom.length_m * i / boom.disk_count);
    result.backbone_m.clear();
    for (const auto& f : disks) result.backbone_m.push_back(f.p);
    tip = RodState{};
    norm = 0.0;
  } else {
    norm = (tip.M - P.tip_moment()).lpNorm<Eigen::Infinity>();
    if (ok && norm > tol) {
      ok = false;
      how = "did not converge: tip moment residual above tolerance";
    }
  }
  FillFromDiskFrames(boom, P.tendons(), disks, result);
  result.tip_twist_rad = tip.twist;
  result.solver_state = M0;
  result.verdict = {ok, iterations, norm / scale, how};
  if (ok) CheckFullTurn(tip.turning, result.verdict);
  return result;
}

}  // namespace cablessail::engine::boom::detail
