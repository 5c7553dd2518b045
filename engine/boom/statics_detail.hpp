// Internal helpers shared by the statics models (not part of the public API).
#pragma once

#include <algorithm>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom::detail {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline Mat3 Hat(const Vec3& v) {
  Mat3 h;
  h << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return h;
}

// Rigid frame: body-to-base rotation R and origin p (base frame).
struct Frame {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Frame Then(const Frame& local) const { return {R * local.R, p + R * local.p}; }
};

// Constant-curvature-and-torsion segment of length h with body curvature u (1/m) and unit
// tangent speed along d3 (inextensible, unshearable): g = exp(h [u; e3]^) in SE(3).
Frame ScrewExp(const Vec3& u, double h);
// Its origin alone (ScrewExp(u, h).p to round-off, without the rotation).
Vec3 ScrewPosition(const Vec3& u, double h);

// A tendon reduced to what the models need: hole angle a(s) = angle0_rad + rate_rad_per_m * s.
struct Tendon {
  double tension_n = 0.0;
  double angle0_rad = 0.0;
  double rate_rad_per_m = 0.0;
};
std::vector<Tendon> PrepareTendons(const StaticsLoad& load, double length_m);

inline Vec3 HoleLocal(const Tendon& t, double radius_m, double s) {
  const double a = t.angle0_rad + t.rate_rad_per_m * s;
  return {radius_m * std::cos(a), radius_m * std::sin(a), 0.0};
}
inline Vec3 HoleLocalRate(const Tendon& t, double radius_m, double s) {
  const double a = t.angle0_rad + t.rate_rad_per_m * s;
  const double k = radius_m * t.rate_rad_per_m;
  return {-k * std::sin(a), k * std::cos(a), 0.0};
}

// Body stiffness diag(E Ixx, E Iyy, G J) in N m^2.
Vec3 BendTwistStiffness(const BoomSpec& boom);
// Weight per length (N/m, base frame); zero without gravity.
Vec3 WeightPerLength(const BoomSpec& boom, const StaticsLoad& load);
// The largest moment the loads can make (N m), floor 1e-300; the residual tolerance scales with it.
double MomentScale(const BoomSpec& boom, const StaticsLoad& load);
bool HasExternalLoads(const BoomSpec& boom, const StaticsLoad& load);

Eigen::Vector4d QuaternionWxyz(const Mat3& R);

// Fills tip pose, tip deflection, disk positions and tendon displacements (straight tendon between
// the holes of consecutive disk frames; frames[0] is the root plate, frames[n] the tip disk).
void FillFromDiskFrames(const BoomSpec& boom, const std::vector<Tendon>& tendons,
                        const std::vector<Frame>& frames, StaticsResult& result);

// Sets converged = false with the message if the backbone turns more than one full turn (it
// would pass through itself: no physical solution).
void CheckFullTurn(double turning_angle_rad, Verdict& verdict);

StaticsResult SolveCc(const BoomSpec& boom, const StaticsLoad& load, const StaticsOptions& options);
StaticsResult SolveChain(const BoomSpec& boom, const StaticsLoad& load, bool prb,
                         const StaticsOptions& options, const StaticsResult* warm_start);
StaticsResult SolveCosserat(const BoomSpec& boom, const StaticsLoad& load,
                            const StaticsOptions& options, const StaticsResult* warm_start);

// Load continuation shared by the Newton (chain) and shooting (cosserat) solvers: the load factor
// λ rises from 0 to 1 in adaptive steps (start 1/8, ×1.5 after a success up to 1/2, halved after a
// failure). `attempt(lambda, target, tolerance)` solves at λ = target from the state at `lambda`
// and commits it on success. Intermediate steps may use the looser 1e-8·scale; the last uses
// `tol`. Returns the λ reached (1 on success).
template <typename Attempt>
double ContinueLoad(double tol, double scale, Attempt&& attempt) {
  double lambda = 0.0, dl = 0.125;
  for (int steps = 0; lambda < 1.0 && steps <= 400 && dl >= 1e-6; ++steps) {
    const double target = std::min(1.0, lambda + dl);
    const double t = target < 1.0 ? std::max(tol, 1e-8 * scale) : tol;
    if (attempt(lambda, target, t)) {
      lambda = target;
      dl = std::min(0.5, dl * 1.5);
    } else {
      dl *= 0.5;
    }
  }
  return lambda;
}

}  // namespace cablessail::engine::boom::detail
