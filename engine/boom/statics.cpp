#include "engine/boom/statics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "engine/boom/statics_detail.hpp"
#include "engine/common/named_enum.hpp"

namespace cablessail::engine::boom {

namespace {
bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }
}  // namespace

FieldErrors StaticsLoad::Validate() const {
  FieldErrors errors;
  for (std::size_t i = 0; i < tendons.size(); ++i) {
    const auto& t = tendons[i];
    const std::string p = "/tendons/" + std::to_string(i);
    if (!std::isfinite(t.tension_n))
      errors.push_back({p + "/tension_n", "must be a finite number"});
    else if (t.tension_n < 0.0)
      errors.push_back({p + "/tension_n", "must be >= 0 (a tendon cannot push)"});
    if (!std::isfinite(t.angle_deg)) errors.push_back({p + "/angle_deg", "must be finite"});
    if (t.routing == TendonRouting::kHelical &&
        (!std::isfinite(t.helical_turns) || t.helical_turns < 0.0))
      errors.push_back({p + "/helical_turns", "must be >= 0"});
  }
  if (gravity_m_s2 && !Finite(*gravity_m_s2)) errors.push_back({"/gravity_m_s2", "must be finite"});
  if (!Finite(tip_force_n)) errors.push_back({"/tip_force_n", "must be finite"});
  if (!Finite(tip_moment_nm)) errors.push_back({"/tip_moment_nm", "must be finite"});
  return errors;
}

namespace {
constexpr NamedEnum<StaticsModel, 4> kModelNames({{{StaticsModel::kCc, "cc"},
                                                   {StaticsModel::kCcsub, "ccsub"},
                                                   {StaticsModel::kCosserat, "cosserat"},
                                                   {StaticsModel::kPrb, "prb"}}});
static_assert(kModelNames.IsDense());
}  // namespace

std::string_view ModelName(StaticsModel model) { return kModelNames.Name(model); }

std::optional<StaticsModel> ParseModel(std::string_view name) { return kModelNames.Parse(name); }

namespace {
constexpr NamedEnum<PrbRouting, 2> kPrbRoutingNames(
    {{{PrbRouting::kGuidedAtJoints, "guided_at_joints"}, {PrbRouting::kDisksOnly, "disks_only"}}});
static_assert(kPrbRoutingNames.IsDense());
}  // namespace

std::string_view PrbRoutingName(PrbRouting routing) { return kPrbRoutingNames.Name(routing); }

std::optional<PrbRouting> ParsePrbRouting(std::string_view name) {
  return kPrbRoutingNames.Parse(name);
}

FieldErrors StaticsOptions::Validate() const {
  FieldErrors errors;
  if (!std::isfinite(residual_tolerance) || residual_tolerance <= 0.0 || residual_tolerance > 1e-2)
    errors.push_back({"/residual_tolerance", "must be in (0, 1e-2]"});
  if (max_iterations < 1) errors.push_back({"/max_iterations", "must be >= 1"});
  if (prb_joints_per_subsegment < 1 || prb_joints_per_subsegment > 50)
    errors.push_back({"/prb_joints_per_subsegment", "must be in [1, 50]"});
  if (prb_routing != PrbRouting::kGuidedAtJoints && prb_routing != PrbRouting::kDisksOnly)
    errors.push_back({"/prb_routing", "unknown routing"});
  if (cosserat_steps < 4 || cosserat_steps > 100000)
    errors.push_back({"/cosserat_steps", "must be in [4, 100000]"});
  if (backbone_samples_per_segment < 1 ||
      backbone_samples_per_segment > kMaxBackboneSamplesPerSegment)
    errors.push_back({"/backbone_samples_per_segment",
                      "must be in [1, " + std::to_string(kMaxBackboneSamplesPerSegment) + "]"});
  return errors;
}

Eigen::Matrix<double, 7, 1> TipPose::AsPoseVector() const {
  Eigen::Matrix<double, 7, 1> v;
  v << position_m, quaternion_wxyz;
  return v;
}

FieldErrors ValidateStatics(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                            const StaticsOptions& options) {
  FieldErrors errors;
  AppendErrors(errors, "/boom", boom.Validate());
  AppendErrors(errors, "/load", load.Validate());
  AppendErrors(errors, "/options", options.Validate());
  if (!errors.empty()) return errors;
  const bool gravity = load.gravity_m_s2 && load.gravity_m_s2->squaredNorm() > 0.0;
  if (gravity && boom.section.area_m2 <= 0.0)
    errors.push_back({"/boom/section/area_m2",
                      "must be > 0 when gravity is given (the preset's area is unknown)"});
  // Helical tendons run through disk holes, straight between disks: the run between two disks
  // turns w l (w = 2 pi turns / L, l = L / disks) and its torsion is sin(w l) / (w l) of a
  // continuous helix's, which reverses past half a turn between disks (the run then passes the
  // boom axis). Every model is held to the windings the disks resolve.
  for (std::size_t i = 0; i < load.tendons.size(); ++i) {
    const auto& t = load.tendons[i];
    if (t.routing != TendonRouting::kHelical || boom.disk_count < 1) continue;
    if (!(std::abs(t.helical_turns) < 0.5 * boom.disk_count))
      errors.push_back({"/load/tendons/" + std::to_string(i) + "/helical_turns",
                        "must be below half a turn between two disks (< " +
                            std::to_string(0.5 * boom.disk_count) + " turns for " +
                            std::to_string(boom.disk_count) +
                            " disks): beyond, the straight tendon run between two disk holes "
                            "passes the boom axis and its torsion reverses"});
  }
  if (model == StaticsModel::kCc &&
      (gravity || load.tip_force_n.squaredNorm() > 0.0 || load.tip_moment_nm.squaredNorm() > 0.0))
    errors.push_back(
        {"/load",
         "model cc takes tendon loads only; use ccsub, cosserat or prb for gravity and "
         "tip loads"});
  return errors;
}

StaticsResult SolveStatics(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                           const StaticsOptions& options, const StaticsResult* warm_start) {
  const FieldErrors errors = ValidateStatics(boom, load, model, options);
  if (!errors.empty()) {
    StaticsResult result;
    result.model = model;
    result.verdict.converged = false;
    result.verdict.message = "invalid input:";
    for (const auto& e : errors) result.verdict.message += " " + e.path + ": " + e.message + ";";
    return result;
  }
  if (warm_start && warm_start->model != model) warm_start = nullptr;
  StaticsResult result;
  switch (model) {
    case StaticsModel::kCc:
      result = detail::SolveCc(boom, load, options);
      break;
    case StaticsModel::kCcsub:
      result = detail::SolveChain(boom, load, /*prb=*/false, options, warm_start);
      break;
    case StaticsModel::kPrb:
      result = detail::SolveChain(boom, load, /*prb=*/true, options, warm_start);
      break;
    case StaticsModel::kCosserat:
      result = detail::SolveCosserat(boom, load, options, warm_start);
      break;
  }
  if (result.verdict.converged) {
    result.verdict.message += HelicalRoutingNote(boom, load, model, options);
    result.verdict.message += DiscretisationNote(boom, load, model, options, result);
  }
  return result;
}

namespace {

// Measured coefficients of ccsub's mean-moment error under transverse loads (statics.hpp,
// DiscretisationNote).
constexpr double kTipForceErrorTimesDisks2 = 0.25;
constexpr double kSelfWeightErrorTimesDisks2 = 0.33;
constexpr double kWarnAboveRelativeError = 0.01;

// The largest turning angle between two consecutive disk-to-disk chords (rad): the bend per disk
// span, kappa l for a uniform bend.
double MaxBendPerSpan(const StaticsResult& r) {
  double worst = 0.0;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero(), last_chord = Eigen::Vector3d::Zero();
  for (const auto& p : r.disk_positions_m) {
    const Eigen::Vector3d chord = p - previous;
    if (last_chord.squaredNorm() > 0.0 && chord.squaredNorm() > 0.0)
      worst = std::max(worst, std::atan2(last_chord.cross(chord).norm(), last_chord.dot(chord)));
    last_chord = chord;
    previous = p;
  }
  return worst;
}

// The twist (rad) the straight tendon runs add through the bend of their own element (statics.hpp,
// DiscretisationNote): sum over elements e of length h with bend rotation theta_e = u_e h (ccsub:
// the subsegments, u from the solver state; guided prb: the joints, theta from the solver state)
// of tau h (r(s_e) . theta_e) / (2 G J), r the hole's offset at the element's point. 0 for the
// models it does not describe (continuous routing, disks-only prb).
double BendTiltTwist(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                     const StaticsOptions& options, const StaticsResult& result) {
  const bool guided =
      model == StaticsModel::kPrb && options.prb_routing == PrbRouting::kGuidedAtJoints;
  if (model != StaticsModel::kCcsub && !guided) return 0.0;
  const int per = guided ? options.prb_joints_per_subsegment : 1;
  const int elements = boom.disk_count * per;
  if (result.solver_state.size() != 3 * elements) return 0.0;
  const double l = boom.length_m / boom.disk_count, h = l / per;
  const double gj = detail::BendTwistStiffness(boom).z();
  double twist = 0.0;
  for (const auto& t : detail::PrepareTendons(load, boom.length_m)) {
    for (int e = 0; e < elements; ++e) {
      // ccsub: the proximal disk; prb: the joint (its hole at the joint's arc length).
      const double s = guided ? (e / per) * l + (e % per + 0.5) * h : e * l;
      const Eigen::Vector3d r = detail::HoleLocal(t, boom.cable_radius_m, s);
      const Eigen::Vector3d theta =
          result.solver_state.segment<3>(3 * e) * (guided ? 1.0 : h);  // rad
      twist += 0.5 * t.tension_n * h * (r.x() * theta.x() + r.y() * theta.y()) / gj;
    }
  }
  return twist;
}

bool HasHelicalTension(const StaticsLoad& load) {
  for (const auto& t : load.tendons)
    if (t.routing == TendonRouting::kHelical && t.helical_turns > 0.0 && t.tension_n > 0.0)
      return true;
  return false;
}

}  // namespace

std::string DiscretisationNote(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                               const StaticsOptions& options, const StaticsResult& result) {
  const bool chain = model == StaticsModel::kCcsub || model == StaticsModel::kPrb;
  if (!chain || boom.disk_count < 1) return "";
  std::string note;
  char buf[560];
  if (HasHelicalTension(load)) {
    const double extra = BendTiltTwist(boom, load, model, options, result);
    const double continuous = result.tip_twist_rad - extra;  // to first order in the element
    const double error = std::abs(continuous) > 0.0 ? std::abs(extra / continuous) : 0.0;
    if (error > kWarnAboveRelativeError) {
      const Eigen::Vector3d k = detail::BendTwistStiffness(boom);
      std::snprintf(buf, sizeof buf,
                    "; warning: helical tendon under a bend (%.3g rad per disk span) not "
                    "perpendicular to its offset (E Ixx %.4g, E Iyy %.4g N m^2): each straight "
                    "run, tilted by the bend of its %s, adds %+.3g rad to the tip twist, %.0f %% "
                    "of the %+.3g rad the continuous rod (cosserat) gives (past 100 %% the sign "
                    "reverses); the error falls as 1 / disks: use cosserat or more disks",
                    MaxBendPerSpan(result), k.x(), k.y(),
                    model == StaticsModel::kCcsub ? "subsegment" : "joint", extra, 100.0 * error,
                    continuous);
      note += buf;
    }
  }
  const bool tip_force = load.tip_force_n.head<2>().squaredNorm() > 0.0;
  const bool weight = load.gravity_m_s2 && load.gravity_m_s2->head<2>().squaredNorm() > 0.0;
  if (model == StaticsModel::kCcsub && (tip_force || weight)) {
    const double n2 = static_cast<double>(boom.disk_count) * boom.disk_count;
    const double error = std::max(tip_force ? kTipForceErrorTimesDisks2 : 0.0,
                                  weight ? kSelfWeightErrorTimesDisks2 : 0.0) /
                         n2;
    if (error > kWarnAboveRelativeError) {
      std::snprintf(buf, sizeof buf,
                    "; warning: ccsub takes the mean moment per subsegment under a transverse %s: "
                    "on %d disks the tip deflection is about -%.1f %% off the elastica (cosserat; "
                    "second order in L / disks); use cosserat for this load",
                    tip_force && weight ? "tip force and self-weight"
                    : tip_force         ? "tip force"
                                        : "self-weight",
                    boom.disk_count, 100.0 * error);
      note += buf;
    }
  }
  return note;
}

double ChordTorsionFactor(double helical_turns, int disk_count) {
  const double wl = 2.0 * std::numbers::pi * helical_turns / disk_count;
  return std::abs(wl) < 1e-12 ? 1.0 : std::sin(wl) / wl;
}

std::string HelicalRoutingNote(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                               const StaticsOptions& options) {
  double worst = 1.0, turns = 0.0;
  for (const auto& t : load.tendons) {
    if (t.routing != TendonRouting::kHelical || t.helical_turns == 0.0) continue;
    const double f = ChordTorsionFactor(t.helical_turns, boom.disk_count);
    if (f <= worst) {
      worst = f;
      turns = t.helical_turns;
    }
  }
  if (turns == 0.0) return "";
  char buf[400];
  const bool continuous = model == StaticsModel::kCc || model == StaticsModel::kCosserat;
  const bool joints =
      model == StaticsModel::kPrb && options.prb_routing == PrbRouting::kGuidedAtJoints;
  std::snprintf(buf, sizeof buf,
                "; helical routing: %.4g turns between disks, the straight runs between disk "
                "holes give %.4f of a continuous helix's torsion%s%s",
                turns / boom.disk_count, worst,
                continuous ? " (this model routes the tendon continuously: its torsion is the "
                             "continuous one; ccsub and disks-only prb route through the disks)"
                : joints   ? " (prb guided at joints routes the tendon through every joint, so its "
                             "torsion lies between the disks' and the continuous one)"
                           : "",
                worst < 0.9 ? "; warning: the winding is barely resolved by the disks" : "");
  return buf;
}

namespace detail {

Frame ScrewExp(const Vec3& u, double h) {
  const Vec3 phi = u * h;
  const double t2 = phi.squaredNorm();
  double a, b, c;  // sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3
  if (t2 < 1e-6) {
    a = 1.0 - t2 / 6.0 + t2 * t2 / 120.0;
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    c = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double t = std::sqrt(t2);
    const double s = std::sin(t), co = std::cos(t);
    a = s / t;
    b = (1.0 - co) / t2;
    c = (t - s) / (t2 * t);
  }
  const Mat3 H = Hat(phi);
  const Mat3 H2 = H * H;
  Frame f;
  f.R = Mat3::Identity() + a * H + b * H2;
  // p = V(phi) * (e3 h), V = I + b H + c H^2
  const Vec3 v(0.0, 0.0, h);
  f.p = v + b * (H * v) + c * (H2 * v);
  return f;
}

Vec3 ScrewPosition(const Vec3& u, double h) {
  const Vec3 phi = u * h;
  const double t2 = phi.squaredNorm();
  double b, c;  // as ScrewExp
  if (t2 < 1e-6) {
    b = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    c = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double t = std::sqrt(t2);
    b = (1.0 - std::cos(t)) / t2;
    c = (t - std::sin(t)) / (t2 * t);
  }
  const Vec3 v(0.0, 0.0, h);
  const Vec3 hv = phi.cross(v);
  return v + b * hv + c * phi.cross(hv);
}

std::vector<Tendon> PrepareTendons(const StaticsLoad& load, double length_m) {
  std::vector<Tendon> out;
  out.reserve(load.tendons.size());
  for (const auto& t : load.tendons) {
    Tendon d;
    d.tension_n = t.tension_n;
    d.angle0_rad = t.angle_deg * std::numbers::pi / 180.0;
    if (t.routing == TendonRouting::kHelical) {
      const double sign = t.handedness == Handedness::kRight ? 1.0 : -1.0;
      d.rate_rad_per_m = sign * 2.0 * std::numbers::pi * t.helical_turns / length_m;
    }
    out.push_back(d);
  }
  return out;
}

Vec3 BendTwistStiffness(const BoomSpec& boom) {
  return {boom.material.youngs_modulus_pa * boom.section.i_xx_m4,
          boom.material.youngs_modulus_pa * boom.section.i_yy_m4,
          boom.material.shear_modulus_pa * boom.section.j_m4};
}

Vec3 WeightPerLength(const BoomSpec& boom, const StaticsLoad& load) {
  if (!load.gravity_m_s2) return Vec3::Zero();
  return boom.material.density_kg_m3 * boom.section.area_m2 * (*load.gravity_m_s2);
}

double MomentScale(const BoomSpec& boom, const StaticsLoad& load) {
  double scale = 0.0;
  for (const auto& t : load.tendons) scale += t.tension_n * boom.cable_radius_m;
  scale += load.tip_force_n.norm() * boom.length_m + load.tip_moment_nm.norm();
  scale += WeightPerLength(boom, load).norm() * boom.length_m * boom.length_m;
  return std::max(scale, 1e-300);
}

bool HasExternalLoads(const BoomSpec& boom, const StaticsLoad& load) {
  return load.tip_force_n.squaredNorm() > 0.0 || load.tip_moment_nm.squaredNorm() > 0.0 ||
         WeightPerLength(boom, load).squaredNorm() > 0.0;
}

Eigen::Vector4d QuaternionWxyz(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  return {q.w(), q.x(), q.y(), q.z()};
}

void FillFromDiskFrames(const BoomSpec& boom, const std::vector<Tendon>& tendons,
                        const std::vector<Frame>& frames, StaticsResult& result) {
  const int n = static_cast<int>(frames.size()) - 1;
  const double seg = boom.length_m / n;
  const double rc = boom.cable_radius_m;
  result.disk_positions_m.clear();
  for (int i = 1; i <= n; ++i) result.disk_positions_m.push_back(frames[i].p);
  const Frame& tip = frames[n];
  result.tip.position_m = tip.p;
  result.tip.quaternion_wxyz = QuaternionWxyz(tip.R);
  result.tip_deflection_m = std::hypot(tip.p.x(), tip.p.y());
  result.tendon_displacement_m.assign(tendons.size(), 0.0);
  for (std::size_t k = 0; k < tendons.size(); ++k) {
    double deformed = 0.0, straight = 0.0;
    Vec3 prev_local = HoleLocal(tendons[k], rc, 0.0);
    Vec3 prev = frames[0].p + frames[0].R * prev_local;
    for (int i = 1; i <= n; ++i) {
      const Vec3 local = HoleLocal(tendons[k], rc, i * seg);
      const Vec3 hole = frames[i].p + frames[i].R * local;
      deformed += (hole - prev).norm();
      straight += std::sqrt(seg * seg + (local - prev_local).squaredNorm());
      prev = hole;
      prev_local = local;
    }
    result.tendon_displacement_m[k] = straight - deformed;
  }
}

void CheckFullTurn(double turning_angle_rad, Verdict& verdict) {
  if (turning_angle_rad > 2.0 * std::numbers::pi * (1.0 + 1e-9)) {
    verdict.converged = false;
    verdict.message =
        "the boom turns more than a full circle and would pass through itself: no physical "
        "solution for these loads";
  }
}

}  // namespace detail
}  // namespace cablessail::engine::boom
