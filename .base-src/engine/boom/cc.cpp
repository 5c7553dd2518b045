// Constant curvature (cc), closed form.
//
// The whole boom is one segment of constant body curvature u (1/m), inextensible and unshearable:
//   g(s) = exp(s [u; e3]^)  (SE(3) screw, root frame = base frame).
// u balances the tendon moment of the straight boom, averaged over the length:
//   K u = - sum_k tau_k <r_k(s) x t_k(s)>,   t_k = (e3 + r_k') / |e3 + r_k'|,
// K = diag(E Ixx, E Iyy, G J) (N m^2), r_k(s) the hole offset (m), tau_k the tension (N). For a
// direct tendon this is u2 = tau rc / (E Iyy) at angle 0, and it is the exact Cosserat (Rucker &
// Webster 2011) solution for direct tendons without external loads. Helical tendons average their
// bending moment over their turns and add the torsion tau rc^2 a' / sqrt(1 + rc^2 a'^2). Tendon
// loads only.
#include <cmath>

#include "engine/boom/statics_detail.hpp"

namespace cablessail::engine::boom::detail {

StaticsResult SolveCc(const BoomSpec& boom, const StaticsLoad& load,
                      const StaticsOptions& options) {
  const std::vector<Tendon> tendons = PrepareTendons(load, boom.length_m);
  const double L = boom.length_m;
  const double rc = boom.cable_radius_m;
  Vec3 moment = Vec3::Zero();  // - sum tau <r x t>
  for (const auto& t : tendons) {
    const double w = t.rate_rad_per_m;
    const double a0 = t.angle0_rad, a1 = t.angle0_rad + w * L;
    double sin_avg, neg_cos_avg;
    if (std::abs(w * L) < 1e-12) {
      sin_avg = std::sin(a0);
      neg_cos_avg = -std::cos(a0);
    } else {
      sin_avg = (std::cos(a0) - std::cos(a1)) / (w * L);
      neg_cos_avg = -(std::sin(a1) - std::sin(a0)) / (w * L);
    }
    const double norm = std::sqrt(1.0 + rc * rc * w * w);
    const Vec3 r_cross_t = Vec3(rc * sin_avg, rc * neg_cos_avg, rc * rc * w) / norm;
    moment -= t.tension_n * r_cross_t;
  }
  const Vec3 K = BendTwistStiffness(boom);
  const Vec3 u = moment.cwiseQuotient(K);

  StaticsResult result;
  result.model = StaticsModel::kCc;
  const int n = boom.disk_count;
  const double seg = L / n;
  std::vector<Frame> frames(n + 1);
  for (int i = 1; i <= n; ++i) frames[i] = ScrewExp(u, i * seg);
  FillFromDiskFrames(boom, tendons, frames, result);
  const int per = options.backbone_samples_per_segment;
  result.backbone_m.reserve(n * per + 1);
  result.backbone_m.push_back(Vec3::Zero());
  for (int k = 1; k <= n * per; ++k) result.backbone_m.push_back(ScrewExp(u, k * L / (n * per)).p);
  result.tip_twist_rad = u.z() * L;
  result.solver_state = u;
  result.verdict = {true, 0, 0.0, "closed form"};
  CheckFullTurn(std::hypot(u.x(), u.y()) * L, result.verdict);
  return result;
}

}  // namespace cablessail::engine::boom::detail
