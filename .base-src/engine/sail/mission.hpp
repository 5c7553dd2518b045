// Mission torque check (thesis ch. 2, Sec. 2.4-2.5, Tables 2.1-2.3 and 2.7-2.10): can cable-bent
// and cable-twisted booms give margin x NASA's attitude-control torque, at what cable tension,
// cable stroke, boom deflection and twist, and what does it cost in thrust?
//
// Cases (sail frame of engine/sail/sail.hpp; boom 0 along +x is the bent boom, the clock angle is
// measured from it):
//   pitch/yaw, from each requirement row at SIA a:
//     a = 0:   one boom bent                               (attitude and stabilisation)
//     a > 0:   clock 90 deg, one boom bent                  (attitude only)
//              clock 0 deg, booms 0 and 2 bent toward the sun side (+z), so one turns toward the
//              sun and the other away                       (attitude and stabilisation)
//     The booms bend in their (e_j, z) plane toward +z under one direct tendon (statics model of
//     engine/boom, usually ccsub); torque = |tau . w_0| (about the in-plane axis normal to the bent
//     boom), required = margin x pitch/yaw requirement.
//   roll, one per requirement row: all four booms twisted equally (simplified / trapezoid from the
//     twist angle; tendon: twist from a helical tendon's tension through the statics model, the
//     sail then as in trapezoid), torque = |tau . z|, required = margin x roll requirement.
// Inversion: the curve (curve_points equally spaced actuations from 0 to the limit) brackets the
// first crossing of the required torque. root_finding "auto" first solves on the curve itself: the
// degree-7 polynomial through the 8 curve points around the crossing, accepted when its root lies
// within a tenth of the tolerance of the degree-6 one through 7 of them (an a-posteriori error
// estimate; the case's other columns come from the same interpolant). The curve depends on
// neither the margin nor the requirement, so points of a margin sweep then cost no statics solve.
// Otherwise (and always with "brent") Brent's method finds the actuation to the stated
// tolerance. Where the statics stops solving below the limit (e.g. past a full circle), the
// largest solvable actuation is bisected and joins the curve, so a root below it is bracketed
// however coarse the grid; the verdict reports it. No crossing: "unreachable", with the largest
// torque on the curve.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/sail/sail.hpp"
#include "engine/sail/srp.hpp"

namespace cablessail::engine::mission {

struct RequirementCase {
  double sia_deg = 0.0;
  double roll_torque_nm = 0.0;       // out-of-plane
  double pitch_yaw_torque_nm = 0.0;  // in-plane
  std::string from;                  // the set(s) the case comes from ("sbir_2022, ecf_2022")
};

struct RequirementSet {
  std::string name;
  std::string source;
  std::vector<RequirementCase> cases;
};

// Named sets for spacecraft "solar_cruiser" and "solar_polar_imager" (nullopt for other names):
//   "sbir_2022" (Table 2.1), "ecf_2022" (Table 2.2);
//   "combined" (Table 2.3 as the thesis printed it: the more demanding of each entry of the two
//     tables, row by row, so SPI's 17 deg SBIR case is replaced by ECF's 35 deg one);
//   "envelope" (beyond the thesis): every case of every set, at a shared SIA the larger of each
//     entry (the same geometry, so the larger requirement binds); each case names its set(s).
std::optional<RequirementSet> NamedRequirements(std::string_view set, std::string_view spacecraft);

struct SpacecraftPreset {
  std::string name;
  double sail_area_m2;       // mission sail area
  std::string boom_preset;   // engine/boom preset
  std::string film;          // engine/sail film preset
  double spreader_length_m;  // roll: attachment radius (thesis Sec. 2.5.2)
  std::string source;
};
const std::vector<SpacecraftPreset>& SpacecraftPresets();
const SpacecraftPreset* FindSpacecraft(std::string_view name);

// Eq 2.3: L = sqrt(A / 2), rounded to whole metres as the thesis does when `rounded`.
double BoomLengthFromArea(double sail_area_m2, bool rounded);
// Eq 2.3 inverted, A = 2 L^2: the area of the square sail whose four booms of length L are its
// half-diagonals (the sail the check loads, whatever the mission's nominal area).
double SailAreaFromBoomLength(double boom_length_m);

enum class Control { kAttitude, kStabilization };
enum class RollMethod { kNone, kSimplified, kTrapezoid, kTendon };
enum class RootFinding { kAuto, kBrent };  // see "Inversion" above
std::string_view RollMethodName(RollMethod m);

struct MissionCheckSpec {
  std::string spacecraft = "custom";
  double nominal_sail_area_m2 = 0.0;  // the mission's area (the sail used is 2 L^2)
  boom::BoomSpec boom;                // length_m = half the sail diagonal
  double spreader_length_m = 0.15;
  sail::SrpModel srp;
  Control control = Control::kAttitude;
  RequirementSet requirements;
  double margin = 2.0;
  boom::StaticsModel boom_model = boom::StaticsModel::kCcsub;
  int elements = 580;  // strips per quadrant along a boom
  double max_tension_n = 100.0;
  double max_twist_deg = 20.0;
  RollMethod roll_method = RollMethod::kTrapezoid;
  double roll_helical_turns = 1.0;  // tendon roll: turns of the helical tendon over the boom
  int curve_points = 21;
  double tension_tolerance_n = 1e-6;
  double twist_tolerance_deg = 1e-6;
  RootFinding root_finding = RootFinding::kAuto;

  // Paths: "/elements", "/margin", "/requirements/cases/0/sia_deg", "/spacecraft/boom/...",
  // "/spacecraft/spreader_length_m", "/srp/..." (the SRP model's own paths under "/srp").
  FieldErrors Validate() const;
};

// The thesis' check of a preset spacecraft: its boom at the rounded Eq 2.3 length, its film and
// spreader, the combined requirements (Table 2.3); other fields at their defaults.
MissionCheckSpec SpecForSpacecraft(std::string_view name);

struct Curve {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

struct PitchYawResult {
  std::string name;  // "sia0", "sia35_clock90", "sia35_clock0"
  double sia_deg = 0.0, clock_deg = 0.0;
  int booms_bent = 1;
  double requirement_nm = 0.0, required_torque_nm = 0.0;
  bool reachable = false;
  // At the required tension (reachable only).
  std::optional<double> required_tension_n, cable_displacement_m, boom_displacement_m,
      normal_force_n, normal_force_loss_pct;
  double undeformed_normal_force_n = 0.0;
  double max_torque_found_nm = 0.0, tension_at_max_torque_n = 0.0;
  // The largest tension (N) the statics solves, when it fails below max_tension_n (bisected
  // between the curve points); the verdict says so. Unset: every tension up to the limit solves.
  std::optional<double> largest_solvable_actuation;
  std::string requirement_source;  // the requirement set(s) the case comes from
  bool interpolated = false;       // the root (and the columns at it) from the curve's interpolant
  Verdict verdict;
  Curve curve;  // tension_n, torque_nm, cable_displacement_m, boom_displacement_m, normal_force_n,
                // normal_force_loss_pct
};

struct RollResult {
  std::string name;  // "sia0", "sia35"
  double sia_deg = 0.0, clock_deg = 0.0;
  RollMethod method = RollMethod::kTrapezoid;
  double requirement_nm = 0.0, required_torque_nm = 0.0;
  bool reachable = false;
  std::optional<double> required_twist_deg, required_tension_n, normal_force_n,
      normal_force_loss_pct;
  double undeformed_normal_force_n = 0.0;
  double max_torque_found_nm = 0.0, actuation_at_max_torque = 0.0;  // deg, or N for tendon
  std::optional<double> largest_solvable_actuation;  // as in PitchYawResult (deg, or N)
  std::string requirement_source;
  bool interpolated = false;  // as in PitchYawResult
  Verdict verdict;
  Curve curve;  // twist_deg (or tension_n, twist_deg), torque_nm, normal_force_n, loss_pct
};

struct MissionCheckResult {
  std::vector<PitchYawResult> pitch_yaw;
  std::vector<RollResult> roll;
  int binding_pitch_yaw = -1;  // index into pitch_yaw
  int binding_roll = -1;       // index into roll (-1 without roll)
  bool pass = false;
  double boom_length_m = 0.0;
  double sail_area_used_m2 = 0.0;
  int statics_solves = 0;
  std::string summary;
};

struct MissionCurves;

// Curves shared between mission checks that differ only in what is applied to them (margin,
// requirement torques): per case geometry the sampled torque curve, and the bent-boom shapes the
// root searches warm-start from. Keyed by the caller's hash of every other input (the jobs layer
// hashes the normalised spec without margin and requirement torques). A hit gives results equal
// to the last bit to a run without it. Bounded by `max_bytes` (least recently used entries go);
// thread-safe; owned by whoever runs the checks (the engine keeps no global state).
class MissionMemo {
 public:
  explicit MissionMemo(std::size_t max_bytes = std::size_t{64} << 20);
  ~MissionMemo();
  MissionMemo(const MissionMemo&) = delete;
  MissionMemo& operator=(const MissionMemo&) = delete;
  std::shared_ptr<const MissionCurves> Find(const std::string& key);
  void Put(const std::string& key, std::shared_ptr<const MissionCurves> curves);
  struct Stats {
    std::uint64_t hits = 0, misses = 0;
    std::size_t entries = 0, bytes = 0;
  };
  Stats stats() const;

 private:
  struct Entry {
    std::shared_ptr<const MissionCurves> curves;
    std::uint64_t last_use = 0;
  };
  std::size_t max_bytes_;
  mutable std::mutex mutex_;
  std::map<std::string, Entry> entries_;
  std::size_t bytes_ = 0;
  std::uint64_t clock_ = 0, hits_ = 0, misses_ = 0;
};

// Pure: validates (throws nothing; an invalid spec gives a failed verdict in the summary and
// pass = false with no cases), runs every case, names the binding ones. Progress in [0, 1];
// throws Cancelled when `progress` returns false. With `memo` and a non-empty `memo_key`, curves
// stored under the key are reused and the ones this run makes are stored.
MissionCheckResult RunMissionCheck(const MissionCheckSpec& spec,
                                   const ProgressCallback& progress = {},
                                   MissionMemo* memo = nullptr, const std::string& memo_key = {});

// Building blocks (exposed for tests and benchmarks).
// The sail with booms `bent` (indices) bent under tendon tension, from a statics result of boom 0
// (the same shape is used for every bent boom); N stations by linear interpolation of the backbone.
std::vector<Eigen::Vector3d> StationsFromBackbone(const std::vector<Eigen::Vector3d>& backbone_m,
                                                  int elements);
std::vector<sail::SailElement> BentSail(double boom_length_m,
                                        const std::vector<Eigen::Vector3d>& stations_boom_frame,
                                        const std::vector<int>& bent_booms);
// Statics options that sample the backbone finely enough for `elements` stations.
boom::StaticsOptions StaticsOptionsFor(const boom::BoomSpec& boom, int elements);

}  // namespace cablessail::engine::mission
