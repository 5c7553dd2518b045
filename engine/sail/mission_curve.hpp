// Internal to the mission check (engine/sail/mission*.cpp): a case's sampled torque curve. The
// points of a curve, the bent-boom shapes the pitch/yaw and tendon-roll curves are made of, and
// the sampling itself (grid, first failed point, bisected largest solvable actuation). See
// mission.hpp for the check as a whole; mission_inversion.hpp finds the root on a curve.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/boom/statics.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/sail.hpp"
#include "engine/sail/sail_arrays.hpp"

namespace cablessail::engine::mission::detail {

inline constexpr double kDeg = std::numbers::pi / 180.0;

// One point of a case's curve, as reported (Curve in mission.hpp) and as interpolated at a root.
// A case fills the fields of its layout (below); the others stay NaN, as do all but the
// actuation at a point the statics could not solve.
struct CurvePoint {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double actuation = kUnset;             // the swept variable: tension (N), or twist (deg) for the
                                         // simplified and trapezoid roll methods
  double twist_deg = kUnset;             // tendon roll: the tip twist the tension gives
  double torque_nm = kUnset;             // about the case's axis, |tau . w|
  double cable_displacement_m = kUnset;  // pitch/yaw: the tendon's stroke
  double boom_displacement_m = kUnset;   // pitch/yaw: the tip deflection
  double normal_force_n = kUnset;
  double normal_force_loss_pct = kUnset;  // 100 (1 - Fn / Fn0), Fn0 the case's flat-sail force
};

// A reported column: its name and the field it shows.
struct CurveColumn {
  const char* name;
  double CurvePoint::*field;
};
using CurveLayout = std::span<const CurveColumn>;

inline constexpr CurveColumn kPitchYawColumns[] = {
    {"tension_n", &CurvePoint::actuation},
    {"torque_nm", &CurvePoint::torque_nm},
    {"cable_displacement_m", &CurvePoint::cable_displacement_m},
    {"boom_displacement_m", &CurvePoint::boom_displacement_m},
    {"normal_force_n", &CurvePoint::normal_force_n},
    {"normal_force_loss_pct", &CurvePoint::normal_force_loss_pct}};
inline constexpr CurveColumn kTwistRollColumns[] = {
    {"twist_deg", &CurvePoint::actuation},
    {"torque_nm", &CurvePoint::torque_nm},
    {"normal_force_n", &CurvePoint::normal_force_n},
    {"normal_force_loss_pct", &CurvePoint::normal_force_loss_pct}};
inline constexpr CurveColumn kTendonRollColumns[] = {
    {"tension_n", &CurvePoint::actuation},
    {"twist_deg", &CurvePoint::twist_deg},
    {"torque_nm", &CurvePoint::torque_nm},
    {"normal_force_n", &CurvePoint::normal_force_n},
    {"normal_force_loss_pct", &CurvePoint::normal_force_loss_pct}};

// The reported table of `points` in `layout`'s columns.
Curve ReportedCurve(const std::vector<CurvePoint>& points, CurveLayout layout);

// One evaluation of a case at an actuation.
struct Sample {
  bool ok = true;    // false: the statics did not solve there (`message` says why)
  CurvePoint point;  // torque_nm is the value the inversion solves for
  std::string message;
};
using CaseEval = std::function<Sample(double actuation)>;

// What a case's curve is before any target is applied: the samples on the grid (and the largest
// solvable actuation when the statics fails below the limit). Depends on the boom, the sail, the
// sun and the grid, not on the margin or the requirement: a memo can share it between runs.
struct CurveSamples {
  std::vector<CurvePoint> points;   // as reported, failed point included
  std::vector<double> xs, torques;  // the solvable points, in order
  Sample first;                     // at zero actuation
  std::optional<double> largest_solvable;
  std::string fail_message;  // the statics' message at the first failed point
  double max_torque = 0.0, x_at_max = 0.0;
  double undeformed_normal_force_n = 0.0;  // the case's Fn0, the loss column's reference
};

// The curve on [0, x_max] at `points` equally spaced actuations up to the first one the statics
// cannot solve, then the largest solvable actuation below that one, bisected to x_tol.
CurveSamples SampleCurve(const CaseEval& eval, double x_max, int points, double x_tol);
// The same for the memo, with the case's undeformed normal force.
std::shared_ptr<const CurveSamples> SharedCurve(const CaseEval& eval, double x_max, int points,
                                                double x_tol, double fn0);
std::size_t CurveBytes(const CurveSamples& c);  // the memo's size estimate

// The tendons the check pulls: one direct tendon at 0 deg bends the boom toward +z (pitch/yaw);
// a right-handed helical one of `turns` turns twists it (tendon roll).
boom::TendonSpec BendingTendon();
boom::TendonSpec RollTendon(double turns);

// A bent boom at one tension: the statics result (without its backbone) and the sail's strips on
// both sides of boom 0 (sail frame). Immutable once made (a memo may share it between runs).
struct BentShape {
  double tension_n = 0.0;
  boom::StaticsResult statics;
  sail::ElementArrays boom0_sides;  // the sail on both sides of boom 0 (sail frame)
};
std::size_t ShapeBytes(const BentShape& s);  // the memo's size estimate

// Statics results by tension, each solve warm-started from the cached tension nearest to it.
class ShapeCache {
 public:
  using Shape = BentShape;

  ShapeCache(const boom::BoomSpec& boom, boom::StaticsModel model, boom::TendonSpec tendon,
             int elements, bool need_stations);

  // Starts from shapes another run made in the same order (a memo's prefix): every later solve
  // then sees the same warm starts as if this run had made them itself.
  void Seed(const std::vector<std::shared_ptr<const Shape>>& prefix, int solves) {
    shapes_ = prefix;
    solves_ = solves;
  }
  // Or makes that prefix itself when first asked for a shape: `make_prefix` runs once, at the
  // first At(), before that call looks for its warm start (a run that needs no shape solves none).
  void BeforeFirstUse(std::function<void()> make_prefix) {
    before_first_use_ = std::move(make_prefix);
  }
  const std::vector<std::shared_ptr<const Shape>>& shapes() const { return shapes_; }

  const Shape& At(double tension);

  int solves() const { return solves_; }
  const boom::StaticsOptions& options() const { return options_; }

 private:
  boom::BoomSpec boom_;
  boom::StaticsModel model_;
  boom::TendonSpec tendon_;
  int elements_;
  bool need_stations_;
  boom::StaticsOptions options_;
  std::vector<std::shared_ptr<const Shape>> shapes_;
  int solves_ = 0;
  std::function<void()> before_first_use_;
};

}  // namespace cablessail::engine::mission::detail
