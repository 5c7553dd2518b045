// Chain models: piecewise constant curvature (ccsub) and pseudo-rigid body (prb).
//
// Both cut the boom at the n disks (s_j = j L / n) into subsegments of length l = L / n and write
// moment equilibrium of everything distal to an "element" at the element's point q_e, in its body
// frame R_e:
//   K_e x_e = R_e^T M_e,
//   M_e = sum_k (h_{d-1,k} - q_e) x tau_k c_{d,k}          tendon k cut in subsegment d
//       + (p_tip - q_e) x F + M_tip + sum_{distal masses i} (y_i - q_e) x W_i,
// where h_{j,k} = p_j + R_j r_k(s_j) is the hole of tendon k in disk j (j = 0 is the root plate)
// and c_{d,k} = (h_{d-1,k} - h_{d,k}) / |h_{d-1,k} - h_{d,k}| the direction of its straight run
// between disks d-1 and d: the tendon forces on all distal disks telescope to this one force
// (tendon frictionless, terminated at the tip disk). F, M_tip are fixed in the base frame; gravity
// W_i is lumped at the centre of each subsegment (ccsub) or rigid link (prb).
//
// ccsub (Rao, Peyron, Lilge, Burgner-Kahrs, Front. Robot. AI 2021, "constant curvature subsegment"
// model used in thesis ch. 2): element j-1 is subsegment j with constant body curvature
// x = u_j = (u1, u2, u3) (1/m); g_j = g_{j-1} exp(l [u_j; e3]^); equilibrium at its proximal disk
// j-1, K = diag(E Ixx, E Iyy, G J) (N m^2), for the tendon terms (Rao et al.'s model). The moment
// of a tip force and of gravity varies along the subsegment (linearly, quadratically), so taking
// it at the proximal disk is first-order wrong in l (+3.5 % tip deflection with 20 disks, +30-45 %
// on 3-4-disk prototypes under gravity); for those loads the subsegment takes the mean moment over
// its arc, (1/l) int_0^l M(s) ds, whose curvature gives the right end rotation:
//   (1/l) int (p_tip - q(s)) x F ds = (p_tip - qbar) x F,  qbar = (1/l) int q(s) ds,
//   distal weight: Gauss points of each distal subsegment (3-point Gauss-Legendre along its arc),
//   own weight w per length: (1/l) int_0^l int_s^l (q(s') - q(s)) ds' ds x w
//                           = [(1/l) int_0^l q(s) (2 s - l) ds] x w.
// prb: each subsegment is m rigid links (lengths h/2, h, ..., h, h/2 with h = l / m) joined by m
// spherical joints with rotation vector x = theta (rad), R = exp([theta]), spring K = diag(E Ixx,
// E Iyy, G J) / h (N m / rad), equilibrium at each joint. Two tendon routings:
//   disks only (PrbRouting::kDisksOnly): the tendon term is the one above, the straight run
//     between disks d-1 and d cut at joint e; this is how the PRB model of Rao et al. (2021,
//     Eqs 9, 12, 17-18) loads its joints (tendon forces at the disks only). Every span between
//     disks is then an eccentrically loaded column (buckling load P_cr of the pinned span chain,
//     about pi^2 E I / l^2): a solve with total tension >= P_cr, or an equilibrium whose
//     finite-difference stiffness has an eigenvalue with non-positive real part, is reported as
//     not converged.
//   guided at joints (PrbRouting::kGuidedAtJoints, default): the tendon also passes a hole at
//     every joint, g_e = q_e + Rm_e r_k(s_e) with the joint's mid frame Rm_e = R_e exp([theta_e]/2)
//     and s_e its arc length, and is straight between consecutive holes (root, joints, disks).
//     Cutting the chain at joint e cuts the tendon at g_e, where it pulls the distal part with
//     -tau_k t_e along the bisector t_e of its incoming and outgoing runs:
//       M_e = sum_k (g_e - q_e) x (-tau_k t_e) + external terms as above,
//     the joint-wise (midpoint) form of the Rucker & Webster tendon moment r x (-tau t); it
//     converges to the cosserat model as m grows and no span is a free column.
//     The joint holes guide the mechanics only, as the continuous routing does in cosserat: the
//     tendon displacement is, as for every model, the path straight between the disk holes.
//
// Solver: Newton on all 3E unknowns with a finite-difference Jacobian (without external loads:
// block diagonal per subsegment for ccsub and disks-only prb, block tridiagonal per joint for
// guided prb, both built from a few colored residual evaluations), backtracking line search on
// |residual|_2, and load continuation when a full step fails. Converged when
// max |K x - R^T M| <= tolerance * moment scale (N m).
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "engine/boom/statics_detail.hpp"

namespace cablessail::engine::boom::detail {

namespace {

using Eigen::VectorXd;

Mat3 RotExp(const Vec3& theta) {
  const double t2 = theta.squaredNorm();
  double a, b;
  if (t2 < 1e-6) {
    a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
  } else {
    const double t = std::sqrt(t2);
    a = std::sin(t) / t;
    b = (1.0 - std::cos(t)) / t2;
  }
  const Mat3 H = Hat(theta);
  return Mat3::Identity() + a * H + b * (H * H);
}

// 3-point Gauss-Legendre on [0, 1] (nodes, weights summing to 1).
constexpr double kGaussNode[3] = {0.1127016653792583, 0.5, 0.8872983346207417};
constexpr double kGaussWeight[3] = {5.0 / 18.0, 8.0 / 18.0, 5.0 / 18.0};

struct LoadPoint {
  Vec3 position;
  Vec3 force;
  int elements_before;  // the point is distal to elements 0 .. elements_before-1
};

enum class JacobianShape { kBlockDiagonal, kBlockTridiagonal, kFull };

class ChainProblem {
 public:
  ChainProblem(const BoomSpec& boom, const StaticsLoad& load, bool prb, int joints, bool guided)
      : n_(boom.disk_count),
        m_(prb ? joints : 1),
        prb_(prb),
        guided_(prb && guided),
        seg_(boom.length_m / boom.disk_count),
        h_(seg_ / m_),
        tendons_(PrepareTendons(load, boom.length_m)),
        force_(load.tip_force_n),
        moment_(load.tip_moment_nm),
        weight_per_length_(WeightPerLength(boom, load)) {
    const Vec3 k = BendTwistStiffness(boom);
    stiffness_ = prb_ ? Vec3(k / h_) : k;
    has_mass_ = weight_per_length_.squaredNorm() > 0.0;
    mean_moment_ = !prb_ && HasExternalLoads(boom, load);
    if (mean_moment_) {
      qbar_.resize(n_);
      own_weight_arm_.resize(n_);
    }
    shape_ = HasExternalLoads(boom, load)
                 ? JacobianShape::kFull
                 : (guided_ ? JacobianShape::kBlockTridiagonal : JacobianShape::kBlockDiagonal);
    const int T = static_cast<int>(tendons_.size());
    hole_local_.resize((n_ + 1) * T);
    for (int d = 0; d <= n_; ++d)
      for (int k = 0; k < T; ++k)
        hole_local_[d * T + k] = HoleLocal(tendons_[k], boom.cable_radius_m, d * seg_);
    if (guided_) {
      joint_hole_local_.resize(n_ * m_ * T);
      for (int e = 0; e < n_ * m_; ++e)
        for (int k = 0; k < T; ++k)
          joint_hole_local_[e * T + k] =
              HoleLocal(tendons_[k], boom.cable_radius_m, (e / m_) * seg_ + (e % m_ + 0.5) * h_);
      guides_.resize((n_ * (m_ + 1) + 1) * T);
      cut_force_.resize(n_ * m_ * T);
    }
    holes_.resize((n_ + 1) * T);
    chords_.resize(n_ * T);
    disk_.resize(n_ + 1);
    elem_.resize(n_ * m_);
    masses_.reserve(has_mass_ ? n_ * (m_ + 3) : 0);
  }

  int elements() const { return n_ * m_; }
  int unknowns() const { return 3 * n_ * m_; }
  int block_size() const { return 3 * m_; }
  JacobianShape shape() const { return shape_; }
  bool guided() const { return guided_; }
  const Vec3& stiffness() const { return stiffness_; }
  const std::vector<Frame>& disks() const { return disk_; }
  const std::vector<Frame>& element_frames() const { return elem_; }
  const std::vector<Tendon>& tendons() const { return tendons_; }
  double segment_length() const { return seg_; }

  void Kinematics(const VectorXd& x) {
    masses_.clear();
    disk_[0] = Frame{};
    if (!prb_) {
      for (int j = 1; j <= n_; ++j) {
        const Vec3 u = x.segment<3>(3 * (j - 1));
        elem_[j - 1] = disk_[j - 1];
        if (mean_moment_) MeanMomentGeometry(j, u);
        disk_[j] = disk_[j - 1].Then(ScrewExp(u, seg_));
      }
      return;
    }
    Frame f;
    for (int d = 1; d <= n_; ++d) {
      double len = 0.5 * h_;
      if (has_mass_)
        masses_.push_back({f.p + f.R.col(2) * (0.5 * len), weight_per_length_ * len, (d - 1) * m_});
      f.p += f.R.col(2) * len;
      for (int i = 0; i < m_; ++i) {
        const int e = (d - 1) * m_ + i;
        elem_[e] = f;
        f.R = f.R * RotExp(x.segment<3>(3 * e));
        len = (i == m_ - 1) ? 0.5 * h_ : h_;
        if (has_mass_)
          masses_.push_back({f.p + f.R.col(2) * (0.5 * len), weight_per_length_ * len, e + 1});
        f.p += f.R.col(2) * len;
      }
      disk_[d] = f;
    }
  }

  // Equilibrium residual (N m) at load factor lambda; false if the tendon geometry degenerates.
  bool Residual(const VectorXd& x, double lambda, VectorXd& r) {
    Kinematics(x);
    const int T = static_cast<int>(tendons_.size());
    for (int d = 0; d <= n_; ++d)
      for (int k = 0; k < T; ++k)
        holes_[d * T + k] = disk_[d].p + disk_[d].R * hole_local_[d * T + k];
    if (guided_) {
      if (!GuidedCutForces(x, lambda)) return false;
    } else {
      for (int d = 1; d <= n_; ++d)
        for (int k = 0; k < T; ++k) {
          const Vec3 v = holes_[(d - 1) * T + k] - holes_[d * T + k];
          const double len = v.norm();
          if (!(len > 1e-9 * seg_)) return false;
          chords_[(d - 1) * T + k] = (lambda * tendons_[k].tension_n / len) * v;
        }
    }
    const Vec3 F = lambda * force_;
    Vec3 sum_force = F;
    Vec3 sum_moment = disk_[n_].p.cross(F) + lambda * moment_;  // about the origin
    std::size_t mi = masses_.size();
    r.resize(unknowns());
    for (int e = elements() - 1; e >= 0; --e) {
      while (mi > 0 && masses_[mi - 1].elements_before > e) {
        --mi;
        const Vec3 w = lambda * masses_[mi].force;
        sum_force += w;
        sum_moment += masses_[mi].position.cross(w);
      }
      const Vec3& q = elem_[e].p;
      // External terms about the proximal point (prb joint) or as the mean over the arc (ccsub).
      Vec3 m = mean_moment_ ? Vec3(sum_moment - qbar_[e].cross(sum_force) +
                                   own_weight_arm_[e].cross(lambda * weight_per_length_))
                            : Vec3(sum_moment - q.cross(sum_force));
      if (guided_) {
        const int g = JointGuide(e);
        for (int k = 0; k < T; ++k) m += (guides_[g * T + k] - q).cross(cut_force_[e * T + k]);
      } else {
        const int d = e / m_ + 1;
        for (int k = 0; k < T; ++k)
          m += (holes_[(d - 1) * T + k] - q).cross(chords_[(d - 1) * T + k]);
      }
      r.segment<3>(3 * e) =
          stiffness_.cwiseProduct(x.segment<3>(3 * e)) - elem_[e].R.transpose() * m;
    }
    return r.allFinite();
  }

 private:
  // ccsub with external loads: the arc mean qbar of subsegment j, the arm (1/l) int q (2 s - l) ds
  // of its own weight, and its weight as Gauss point masses distal to the elements before it.
  void MeanMomentGeometry(int j, const Vec3& u) {
    Vec3 qbar = Vec3::Zero(), arm = Vec3::Zero();
    for (int g = 0; g < 3; ++g) {
      const double sg = kGaussNode[g] * seg_;
      const Vec3 p = disk_[j - 1].Then(ScrewExp(u, sg)).p;
      qbar += kGaussWeight[g] * p;
      arm += kGaussWeight[g] * (2.0 * sg - seg_) * p;
      if (has_mass_) masses_.push_back({p, weight_per_length_ * (seg_ * kGaussWeight[g]), j - 1});
    }
    qbar_[j - 1] = qbar;
    own_weight_arm_[j - 1] = has_mass_ ? arm : Vec3::Zero();
  }

  // Guide (hole) index of joint e in the order root, joints and disk of subsegment 1, ...
  int JointGuide(int e) const { return 1 + (e / m_) * (m_ + 1) + e % m_; }

  void GuidePositions(const VectorXd& x) {
    const int T = static_cast<int>(tendons_.size());
    for (int k = 0; k < T; ++k) guides_[k] = hole_local_[k];  // root plate, s = 0
    for (int d = 1; d <= n_; ++d) {
      for (int i = 0; i < m_; ++i) {
        const int e = (d - 1) * m_ + i;
        const Mat3 mid = elem_[e].R * RotExp(0.5 * x.segment<3>(3 * e));
        for (int k = 0; k < T; ++k)
          guides_[JointGuide(e) * T + k] = elem_[e].p + mid * joint_hole_local_[e * T + k];
      }
      for (int k = 0; k < T; ++k)
        guides_[d * (m_ + 1) * T + k] = disk_[d].p + disk_[d].R * hole_local_[d * T + k];
    }
  }

  // Tendon force at each joint cut on the distal part: -lambda tau t_e at g_e.
  bool GuidedCutForces(const VectorXd& x, double lambda) {
    GuidePositions(x);
    const int T = static_cast<int>(tendons_.size());
    for (int e = 0; e < n_ * m_; ++e) {
      const int g = JointGuide(e);
      for (int k = 0; k < T; ++k) {
        const Vec3 in = guides_[g * T + k] - guides_[(g - 1) * T + k];
        const Vec3 out = guides_[(g + 1) * T + k] - guides_[g * T + k];
        const double l_in = in.norm(), l_out = out.norm();
        if (!(l_in > 1e-9 * h_) || !(l_out > 1e-9 * h_)) return false;
        const Vec3 t = in / l_in + out / l_out;
        const double l_t = t.norm();
        if (!(l_t > 1e-9)) return false;  // the tendon folds back on itself
        cut_force_[e * T + k] = (-lambda * tendons_[k].tension_n / l_t) * t;
      }
    }
    return true;
  }

  int n_, m_;
  bool prb_;
  bool guided_;
  double seg_, h_;
  std::vector<Tendon> tendons_;
  Vec3 force_, moment_, weight_per_length_;
  Vec3 stiffness_;
  bool has_mass_ = false;
  bool mean_moment_ = false;                 // ccsub with tip force, tip moment or gravity
  std::vector<Vec3> qbar_, own_weight_arm_;  // per subsegment (mean_moment_)
  JacobianShape shape_ = JacobianShape::kBlockDiagonal;
  std::vector<Vec3> hole_local_, holes_, chords_;
  std::vector<Vec3> joint_hole_local_, guides_, cut_force_;  // guided prb
  std::vector<Frame> disk_, elem_;
  std::vector<LoadPoint> masses_;
};

struct NewtonWork {
  VectorXd r, r_try, r_pert, x_try, x_pert, dx;
  Eigen::MatrixXd jac;
  Eigen::MatrixXd block;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  std::vector<Mat3> lower, diag, upper;  // block tridiagonal Jacobian, 3 x 3 blocks per joint
  std::vector<Eigen::PartialPivLU<Mat3>> pivots;
};

// Finite-difference step for unknown i.
double FdStep(const ChainProblem& P, const VectorXd& x, double moment_scale, int i) {
  const double typical = moment_scale / P.stiffness()(i % 3);
  return 1e-7 * std::max(std::abs(x(i)), typical);
}

// Block tridiagonal Jacobian (joint e depends on joints e-1, e, e+1) from 9 residual
// evaluations: joints of one color (e mod 3) are perturbed together.
bool TridiagonalJacobian(ChainProblem& P, const VectorXd& x, double lambda, double moment_scale,
                         NewtonWork& w) {
  const int E = P.unknowns() / 3;
  w.lower.assign(E, Mat3::Zero());
  w.diag.assign(E, Mat3::Zero());
  w.upper.assign(E, Mat3::Zero());
  for (int color = 0; color < 3; ++color)
    for (int c = 0; c < 3; ++c) {
      w.x_pert = x;
      for (int j = color; j < E; j += 3)
        w.x_pert(3 * j + c) += FdStep(P, x, moment_scale, 3 * j + c);
      if (!P.Residual(w.x_pert, lambda, w.r_pert)) return false;
      for (int e = 0; e < E; ++e)
        for (int j = std::max(0, e - 1); j <= std::min(E - 1, e + 1); ++j) {
          if (j % 3 != color) continue;
          const Vec3 col = (w.r_pert.segment<3>(3 * e) - w.r.segment<3>(3 * e)) /
                           FdStep(P, x, moment_scale, 3 * j + c);
          (j < e ? w.lower : j == e ? w.diag : w.upper)[e].col(c) = col;
        }
    }
  return true;
}

// Solves the block tridiagonal system J dx = -r (block Thomas algorithm).
bool SolveTridiagonal(NewtonWork& w) {
  const int E = static_cast<int>(w.diag.size());
  w.pivots.resize(E);
  w.dx.resize(3 * E);
  for (int e = 0; e < E; ++e) {
    Vec3 rhs = -w.r.segment<3>(3 * e);
    if (e > 0) {
      const Mat3 L = w.lower[e] * w.pivots[e - 1].inverse();
      w.diag[e] -= L * w.upper[e - 1];
      rhs -= L * w.dx.segment<3>(3 * (e - 1));
    }
    w.pivots[e].compute(w.diag[e]);
    w.dx.segment<3>(3 * e) = rhs;
  }
  for (int e = E - 1; e >= 0; --e) {
    Vec3 rhs = w.dx.segment<3>(3 * e);
    if (e < E - 1) rhs -= w.upper[e] * w.dx.segment<3>(3 * (e + 1));
    w.dx.segment<3>(3 * e) = w.pivots[e].solve(rhs);
  }
  return w.dx.allFinite();
}

// Full finite-difference Jacobian at x (into w.jac; w.r must hold the residual at x).
bool FullJacobian(ChainProblem& P, const VectorXd& x, double lambda, double moment_scale,
                  NewtonWork& w) {
  const int N = P.unknowns();
  w.jac.resize(N, N);
  for (int c = 0; c < N; ++c) {
    w.x_pert = x;
    const double h = FdStep(P, x, moment_scale, c);
    w.x_pert(c) += h;
    if (!P.Residual(w.x_pert, lambda, w.r_pert)) return false;
    w.jac.col(c) = (w.r_pert - w.r) / h;
  }
  return true;
}

// Newton with backtracking line search at load factor lambda. Returns true when max |r| <= tol.
bool Newton(ChainProblem& P, VectorXd& x, double lambda, double tol, int max_iterations,
            double moment_scale, NewtonWork& w, int& iterations, double& final_norm) {
  const int N = P.unknowns();
  const int B = P.block_size();
  if (!P.Residual(x, lambda, w.r)) return false;
  double norm2 = w.r.norm();
  for (int it = 0;; ++it) {
    final_norm = w.r.lpNorm<Eigen::Infinity>();
    if (final_norm <= tol) return true;
    if (it >= max_iterations) return false;
    ++iterations;
    // Finite-difference Jacobian.
    auto step = [&](int i) { return FdStep(P, x, moment_scale, i); };
    w.dx.resize(N);
    if (P.shape() == JacobianShape::kBlockTridiagonal) {
      if (!TridiagonalJacobian(P, x, lambda, moment_scale, w) || !SolveTridiagonal(w)) {
        // Fall back to the full Jacobian with pivoting across blocks.
        if (!P.Residual(x, lambda, w.r) || !FullJacobian(P, x, lambda, moment_scale, w))
          return false;
        w.lu.compute(w.jac);
        w.dx = -w.lu.solve(w.r);
      }
    } else if (P.shape() == JacobianShape::kBlockDiagonal) {
      // Columns c of all blocks at once (the blocks do not interact).
      w.jac.resize(B, N);
      for (int c = 0; c < B; ++c) {
        w.x_pert = x;
        for (int b = c; b < N; b += B) w.x_pert(b) += step(b);
        if (!P.Residual(w.x_pert, lambda, w.r_pert)) return false;
        for (int b = 0; b < N / B; ++b) {
          const int col = b * B + c;
          w.jac.block(0, col, B, 1) =
              (w.r_pert.segment(b * B, B) - w.r.segment(b * B, B)) / step(col);
        }
      }
      for (int b = 0; b < N / B; ++b) {
        if (B == 3) {
          const Mat3 J = w.jac.block<3, 3>(0, 3 * b);
          w.dx.segment<3>(3 * b) = -J.partialPivLu().solve(w.r.segment<3>(3 * b));
        } else {
          w.block = w.jac.block(0, b * B, B, B);
          w.lu.compute(w.block);
          w.dx.segment(b * B, B) = -w.lu.solve(w.r.segment(b * B, B));
        }
      }
    } else {
      if (!FullJacobian(P, x, lambda, moment_scale, w)) return false;
      w.lu.compute(w.jac);
      w.dx = -w.lu.solve(w.r);
    }
    if (!w.dx.allFinite()) return false;
    // Backtracking line search on |r|_2.
    double alpha = 1.0;
    bool accepted = false;
    for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
      w.x_try = x + alpha * w.dx;
      if (P.Residual(w.x_try, lambda, w.r_try)) {
        const double n2 = w.r_try.norm();
        if (n2 < (1.0 - 1e-4 * alpha) * norm2 || n2 <= tol) {
          accepted = true;
          break;
        }
      }
    }
    if (!accepted) return false;
    x.swap(w.x_try);
    w.r.swap(w.r_try);
    norm2 = w.r.norm();
  }
}

// Buckling load (N) of one span between disks as a pinned-pinned chain of links h/2, h, ..., h,
// h/2 with m joint springs EI / h: smallest P with (K - P G) w = 0 for the joint deflections w
// (K = B^T diag(EI / h) B with joint angles B w, G = A^T diag(link lengths) A with link slopes
// A w). Tends to pi^2 EI / l^2 as m grows (0.91 of it for m = 3).
double SpanBucklingLoad(double span_m, int m, double bending_stiffness_nm2) {
  const double h = span_m / m;
  std::vector<double> link(m + 1, h);
  link.front() = link.back() = 0.5 * h;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(m + 1, m);
  for (int j = 0; j <= m; ++j) {
    if (j < m) A(j, j) += 1.0 / link[j];
    if (j > 0) A(j, j - 1) -= 1.0 / link[j];
  }
  const Eigen::MatrixXd B = A.bottomRows(m) - A.topRows(m);
  const Eigen::VectorXd lengths = Eigen::Map<const Eigen::VectorXd>(link.data(), m + 1);
  const Eigen::MatrixXd K = (bending_stiffness_nm2 / h) * (B.transpose() * B);
  const Eigen::MatrixXd G = A.transpose() * lengths.asDiagonal() * A;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K, G, Eigen::EigenvaluesOnly);
  return eig.info() == Eigen::Success ? eig.eigenvalues().minCoeff() : 0.0;
}

// Smallest real part of the eigenvalues of the equilibrium's finite-difference stiffness
// dr/dx (N m / rad); <= 0 means the equilibrium is not stable.
double SmallestStiffnessEigenvalue(ChainProblem& P, const VectorXd& x, double moment_scale,
                                   NewtonWork& w) {
  if (!P.Residual(x, 1.0, w.r)) return -1.0;
  const int N = P.unknowns();
  const bool blocks = P.shape() == JacobianShape::kBlockDiagonal;
  const int B = blocks ? P.block_size() : N;
  if (blocks) {
    // Without external loads the stiffness is block diagonal per subsegment: perturb column c of
    // every block at once.
    w.jac.resize(B, N);
    for (int c = 0; c < B; ++c) {
      w.x_pert = x;
      for (int i = c; i < N; i += B) w.x_pert(i) += FdStep(P, x, moment_scale, i);
      if (!P.Residual(w.x_pert, 1.0, w.r_pert)) return -1.0;
      for (int b = 0; b < N; b += B)
        w.jac.block(0, b + c, B, 1) =
            (w.r_pert.segment(b, B) - w.r.segment(b, B)) / FdStep(P, x, moment_scale, b + c);
    }
  } else if (!FullJacobian(P, x, 1.0, moment_scale, w)) {
    return -1.0;
  }
  double smallest = std::numeric_limits<double>::infinity();
  for (int b = 0; b < N; b += B) {
    w.block = w.jac.block(blocks ? 0 : b, b, B, B);
    Eigen::EigenSolver<Eigen::MatrixXd> eig(w.block, /*computeEigenvectors=*/false);
    if (eig.info() != Eigen::Success) return -1.0;
    smallest = std::min(smallest, eig.eigenvalues().real().minCoeff());
  }
  return smallest;
}

// The backbone sampled between the disks (ccsub: `backbone_samples_per_segment` points along
// each subsegment's screw motion; prb: its joints) and the tip twist into `result`; returns the
// total turning of the backbone (rad), which the full-turn check reads.
double FillBackbone(const BoomSpec& boom, ChainProblem& P, bool prb, const StaticsOptions& options,
                    const VectorXd& x, StaticsResult& result) {
  const std::vector<Frame>& disks = P.disks();
  const int n = boom.disk_count;
  const int per = options.backbone_samples_per_segment;
  result.backbone_m.reserve(prb ? 1 + P.elements() + n : 1 + n * per);
  result.backbone_m.push_back(Vec3::Zero());
  double twist = 0.0, turning = 0.0;
  if (!prb) {
    const double seg = P.segment_length();
    for (int j = 1; j <= n; ++j) {
      const Vec3 u = x.segment<3>(3 * (j - 1));
      for (int k = 1; k <= per; ++k)
        result.backbone_m.push_back(disks[j - 1].p +
                                    disks[j - 1].R * ScrewPosition(u, seg * k / per));
      twist += u.z() * seg;
      turning += std::hypot(u.x(), u.y()) * seg;
    }
  } else {
    const int m = options.prb_joints_per_subsegment;
    const auto& joints = P.element_frames();
    for (int d = 1; d <= n; ++d) {
      for (int i = 0; i < m; ++i) result.backbone_m.push_back(joints[(d - 1) * m + i].p);
      result.backbone_m.push_back(disks[d].p);
    }
    for (int e = 0; e < P.elements(); ++e) {
      twist += x(3 * e + 2);
      turning += std::hypot(x(3 * e), x(3 * e + 1));
    }
  }
  result.tip_twist_rad = twist;
  return turning;
}

}  // namespace

StaticsResult SolveChain(const BoomSpec& boom, const StaticsLoad& load, bool prb,
                         const StaticsOptions& options, const StaticsResult* warm_start) {
  const bool guided = options.prb_routing == PrbRouting::kGuidedAtJoints;
  ChainProblem P(boom, load, prb, options.prb_joints_per_subsegment, guided);
  StaticsResult result;
  result.model = prb ? StaticsModel::kPrb : StaticsModel::kCcsub;
  const int N = P.unknowns();
  const double scale = MomentScale(boom, load);
  const double tol = options.residual_tolerance * scale;
  VectorXd x = VectorXd::Zero(N);
  const bool loaded = scale > 1e-200;
  bool warm = false;
  if (loaded && warm_start && warm_start->solver_state.size() == N &&
      warm_start->solver_state.allFinite()) {
    x = warm_start->solver_state;
    warm = true;
  }
  NewtonWork work;
  int iterations = 0;
  double norm = 0.0;
  bool ok = true;
  std::string how = warm ? "converged (warm start)" : "converged";
  if (loaded) {
    VectorXd x_full = x;
    ok = Newton(P, x_full, 1.0, tol, options.max_iterations, scale, work, iterations, norm);
    if (ok) {
      x = x_full;
    } else {
      // Load continuation from the unloaded straight boom.
      x.setZero();
      const double lambda = detail::ContinueLoad(tol, scale, [&](double, double target, double t) {
        VectorXd x_try = x;
        if (!Newton(P, x_try, target, t, options.max_iterations, scale, work, iterations, norm))
          return false;
        x = x_try;
        return true;
      });
      ok = lambda >= 1.0;
      how = ok ? "converged (load continuation)"
               : "did not converge: load continuation stalled at " +
                     std::to_string(lambda * 100.0) + " % of the load";
    }
  }
  // Final state and residual.
  VectorXd r;
  const bool geometry_ok = P.Residual(x, 1.0, r);
  norm = geometry_ok ? r.lpNorm<Eigen::Infinity>() : 0.0;
  if (!geometry_ok || !x.allFinite()) {
    ok = false;
    how = "did not converge: degenerate tendon geometry (a tendon run has zero length)";
  }
  if (!ok || !geometry_ok) {
    // Report the straight boom rather than a meaningless iterate; the verdict says it failed.
    if (!geometry_ok || !x.allFinite()) x.setZero();
    P.Residual(x, 1.0, r);
  }
  // prb with disks-only routing: beyond the span's column limit the backbone buckles between
  // disks; an equilibrium found there (or an unstable one below it) is not an answer.
  if (prb && !P.guided() && ok && loaded) {
    double compression_n = 0.0;
    for (const auto& t : P.tendons()) compression_n += t.tension_n;
    const Vec3 k = BendTwistStiffness(boom);
    const double limit_n = SpanBucklingLoad(P.segment_length(), options.prb_joints_per_subsegment,
                                            std::min(k.x(), k.y()));
    if (compression_n >= limit_n) {
      ok = false;
      how =
          "did not converge: disks-only tendon routing beyond the column limit of a span "
          "between disks (tension " +
          std::to_string(compression_n) + " N >= span buckling load " + std::to_string(limit_n) +
          " N): the backbone buckles between disks";
    } else if (SmallestStiffnessEigenvalue(P, x, scale, work) <= 0.0) {
      ok = false;
      how =
          "did not converge: unstable equilibrium (stiffness not positive), disks-only tendon "
          "routing near the column limit of a span between disks";
    }
    if (ok && compression_n > 0.5 * limit_n)
      how += "; note: disks-only routing at " + std::to_string(100.0 * compression_n / limit_n) +
             " % of the span buckling load, the spans bow between disks (beam-column)";
    P.Residual(x, 1.0, r);
  }
  const std::vector<Frame>& disks = P.disks();
  FillFromDiskFrames(boom, P.tendons(), disks, result);

  const double turning = FillBackbone(boom, P, prb, options, x, result);
  result.solver_state = x;
  result.verdict.converged = ok;
  result.verdict.iterations = iterations;
  result.verdict.residual = norm / scale;
  result.verdict.message = loaded ? how : "unloaded: straight boom";
  if (ok) CheckFullTurn(turning, result.verdict);
  return result;
}

}  // namespace cablessail::engine::boom::detail
