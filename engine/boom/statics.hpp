// Tendon-driven boom statics: for given tendon tensions (and optional gravity, tip force and tip
// moment) find the equilibrium shape of the boom, its tip pose and how far each tendon moved.
//
// Frames and units (SI): root at the origin, undeformed backbone along +x3. A tendon hole sits at
// r_k(s) = rc [cos a_k(s), sin a_k(s), 0] in the body frame of the backbone at arc length s; a
// `direct` tendon at angle 0 bends the boom toward +x1 (curvature u2 > 0, rotation about +x2, qy >
// 0). Pose = [x1, x2, x3, qw, qx, qy, qz] (quaternion of the tip body frame w.r.t. the base frame).
// Tip force and tip moment are fixed in the base frame. Tendons are frictionless, terminated at the
// tip disk and, for the path length, straight between consecutive disks (holes at the root plate,
// s = 0, and at every disk).
//
// Models (each file states its equations):
//   cc       constant curvature, closed form (cc.cpp);
//   ccsub    piecewise constant curvature between disks, equilibrium at each disk (chain.cpp), the
//            thesis' chapter 2 model after Rao, Peyron, Lilge, Burgner-Kahrs (Front. Robot. AI
//            2021);
//   cosserat Kirchhoff rod with tendon loads after Rucker & Webster (IEEE T-RO 2011), shooting
//            (cosserat.cpp);
//   prb      pseudo-rigid body: rigid links and 3-DoF spring joints (chain.cpp). Tendon routing per
//            StaticsOptions::prb_routing: guided through a hole at every joint (default) or only
//            at the disks (each span between disks is then an eccentrically loaded column).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/boom/boom.hpp"
#include "engine/common/status.hpp"

namespace cablessail::engine::boom {

enum class TendonRouting { kDirect, kHelical };
// kRight: the hole angle increases with s (counter-clockwise seen from the tip looking at the root,
// i.e. positive about +x3); kLeft: decreases.
enum class Handedness { kRight, kLeft };

struct TendonSpec {
  TendonRouting routing = TendonRouting::kDirect;
  double angle_deg = 0.0;      // hole angle at the root, from +x1 toward +x2
  double helical_turns = 0.0;  // helical only: turns of the hole around the boom over its length
  Handedness handedness = Handedness::kRight;
  double tension_n = 0.0;  // >= 0
};

struct StaticsLoad {
  std::vector<TendonSpec> tendons;
  std::optional<Eigen::Vector3d> gravity_m_s2;              // base frame
  Eigen::Vector3d tip_force_n = Eigen::Vector3d::Zero();    // base frame, fixed direction
  Eigen::Vector3d tip_moment_nm = Eigen::Vector3d::Zero();  // base frame, fixed direction

  // Paths relative to the load ("/tendons/0/tension_n": "must be >= 0").
  FieldErrors Validate() const;
};

enum class StaticsModel { kCc, kCcsub, kCosserat, kPrb };
std::string_view ModelName(StaticsModel model);  // "cc", "ccsub", "cosserat", "prb"
std::optional<StaticsModel> ParseModel(std::string_view name);

// prb tendon routing.
//   kGuidedAtJoints: the tendon passes a hole at every joint (and at every disk); the load on the
//     chain is the tendon tension at each joint cut, so no span between guides is a free column.
//     Converges to the continuously guided tendon of Rucker & Webster (the cosserat model).
//   kDisksOnly: the tendon is straight from disk to disk and loads the chain only at the disks
//     (as in the PRB model of Rao et al. 2021, Eqs 9, 12, 17-18). Each span between disks is an
//     eccentrically loaded column: beyond its buckling load the verdict says so.
enum class PrbRouting { kGuidedAtJoints, kDisksOnly };
std::string_view PrbRoutingName(PrbRouting routing);  // "guided_at_joints", "disks_only"
std::optional<PrbRouting> ParsePrbRouting(std::string_view name);

// The finest backbone sampling a solve returns (samples per subsegment); callers that derive the
// sampling from a resolution of their own clamp to it and interpolate (engine/sail/mission.cpp).
inline constexpr int kMaxBackboneSamplesPerSegment = 1000;

struct StaticsOptions {
  // Converged when max |equilibrium moment residual| <= residual_tolerance * moment scale, where
  // the scale is the largest moment the loads can produce (sum tension * cable radius + |F| L +
  // |M| + weight * L).
  double residual_tolerance = 1e-10;
  int max_iterations = 100;           // Newton iterations (per continuation step)
  int prb_joints_per_subsegment = 3;  // prb: joints between two consecutive disks
  PrbRouting prb_routing = PrbRouting::kGuidedAtJoints;  // prb: where the tendon is guided
  int cosserat_steps = 100;  // cosserat: RK4 steps over the length (rounded up per disk)
  int backbone_samples_per_segment = 4;  // sample points per subsegment in backbone_m

  FieldErrors Validate() const;
};

struct TipPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector4d quaternion_wxyz = Eigen::Vector4d(1, 0, 0, 0);
  Eigen::Matrix<double, 7, 1> AsPoseVector() const;  // [x1, x2, x3, qw, qx, qy, qz]
};

struct StaticsResult {
  StaticsModel model = StaticsModel::kCcsub;
  TipPose tip;
  double tip_deflection_m = 0.0;                  // distance of the tip from the x3 axis
  std::vector<Eigen::Vector3d> disk_positions_m;  // disks 1..n (tip last), base frame
  std::vector<Eigen::Vector3d> backbone_m;        // backbone samples from root to tip
  std::vector<double> tendon_displacement_m;      // per tendon, base-to-tip path shortening
  double tip_twist_rad = 0.0;                     // integral of the torsion u3 over the length
  Verdict verdict;
  // Solver unknowns for warm starts (ccsub: curvature per subsegment; prb: joint rotation vectors;
  // cosserat: root moment). Opaque to callers.
  Eigen::VectorXd solver_state;
};

// Validates boom, load and options (paths "/boom/...", "/load/...", "/options/...") and what a
// model needs (gravity needs a known section area; cc takes tendon loads only).
FieldErrors ValidateStatics(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                            const StaticsOptions& options);

// Helical tendon through disk holes, straight between disks: the torsion of a run between two
// disks over that of a continuous helix, sin(w l) / (w l), w l = 2 pi turns / disk_count.
double ChordTorsionFactor(double helical_turns, int disk_count);
// "" without helical tendons; else a note on how the disks resolve the winding and how the model
// routes it (appended to a converged verdict by SolveStatics).
std::string HelicalRoutingNote(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                               const StaticsOptions& options);

// Warnings where a disk-discretised model is known to be more than 1 % off the continuous rod
// (cosserat), "" elsewhere (appended to a converged verdict):
//  - a helical tendon under a bend that is not perpendicular to its offset (a section with
//    E Ixx != E Iyy, or external loads): ccsub writes each subsegment's moment at its proximal
//    disk, where the straight run to the next disk is tilted by the subsegment's own bend
//    (its end lies l^2 u / 2 off the axis), so the run's moment about the axis picks up
//    tau l (r . u) / 2, first order in l, which the continuous rod does not have. Its twist,
//    sum of tau l^2 (r . u) / (2 G J) over the subsegments, is evaluated from the solution and
//    stated against the rest of the twist (the same at the joints of guided prb, h = l / joints;
//    disks-only prb has other span errors and is not estimated). Measured against cosserat (2000
//    steps) on solar_cruiser (E Ixx 124, E Iyy 85 N m^2): 0.1-1.0 turns, 0 and 45 deg, 20 and 80
//    disks: the estimate is the difference to within 1 % of the twist (ccsub +0.01448 estimated
//    for +0.01440 at a quarter turn, 100 N, 20 disks, where the sign reverses). Whole and half
//    turns sum to ~0 (the mission's tendon roll is silent);
//  - ccsub under a transverse tip force or self-weight: the mean moment per subsegment is
//    second order in L / disks, tip deflection about -0.25 / n^2 (tip force) and -0.33 / n^2
//    (self-weight) of the elastica's (measured -0.06 % / -0.08 % on 20 disks, -1.2 ... -3.7 % on
//    the 3-4-disk prototypes).
std::string DiscretisationNote(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                               const StaticsOptions& options, const StaticsResult& result);

// Solves the statics. Invalid input or a failed solve come back as a Verdict with converged = false
// (never NaN). `warm_start` (a previous result of the same model and boom) seeds the solver.
StaticsResult SolveStatics(const BoomSpec& boom, const StaticsLoad& load, StaticsModel model,
                           const StaticsOptions& options = {},
                           const StaticsResult* warm_start = nullptr);

}  // namespace cablessail::engine::boom
