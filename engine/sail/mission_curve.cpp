// A mission case's sampled torque curve (see mission_curve.hpp): the sail stations along a bent
// boom, the warm-started statics shapes by tension, and the sampling of a curve on its grid with
// the bisection of the largest solvable actuation.
#include "engine/sail/mission_curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace cablessail::engine::mission {

using Eigen::Vector3d;

std::vector<Vector3d> StationsFromBackbone(const std::vector<Vector3d>& backbone, int n) {
  // Stations at equal arc length s_i = i S / n along the sampled backbone, S its polyline length,
  // whatever the spacing of the samples (ccsub samples each subsegment evenly; prb returns its
  // joints, which are not evenly spaced). The backbone is inextensible, so S is the boom length up
  // to the chord error of the sampling.
  std::vector<Vector3d> out(n + 1);
  const int m = static_cast<int>(backbone.size()) - 1;
  std::vector<double> arc(m + 1, 0.0);
  for (int k = 1; k <= m; ++k) arc[k] = arc[k - 1] + (backbone[k] - backbone[k - 1]).norm();
  const double total = arc[m];
  int k = 0;
  for (int i = 0; i <= n; ++i) {
    const double s = total * i / n;
    while (k < m - 1 && arc[k + 1] < s) ++k;
    const double span = arc[k + 1] - arc[k];
    const double t = span > 0.0 ? std::clamp((s - arc[k]) / span, 0.0, 1.0) : 0.0;
    out[i] = (1.0 - t) * backbone[k] + t * backbone[k + 1];
  }
  out[0] = backbone.front();
  out[n] = backbone.back();
  return out;
}

std::vector<sail::SailElement> BentSail(double L, const std::vector<Vector3d>& stations,
                                        const std::vector<int>& bent_booms) {
  std::vector<sail::BentBoom> bent;
  for (int j : bent_booms) {
    sail::BentBoom b;
    b.boom = j;
    b.stations_m.reserve(stations.size());
    for (const auto& p : stations) b.stations_m.push_back(sail::BoomToSail(p, j, +1.0));
    bent.push_back(std::move(b));
  }
  return sail::BentSailElements(L, bent);
}

boom::StaticsOptions StaticsOptionsFor(const boom::BoomSpec& boom, int elements) {
  boom::StaticsOptions o;
  const int disks = std::max(1, boom.disk_count);
  // One sample per strip where the statics allows it; beyond that the stations interpolate
  // linearly between samples l / 1000 apart (a chord error of (u l / 1000)^2 / 8, negligible).
  o.backbone_samples_per_segment =
      std::clamp((elements + disks - 1) / disks, 1, boom::kMaxBackboneSamplesPerSegment);
  return o;
}

namespace detail {

// Bytes the memo counts for a shape's and a curve's vectors beyond their structs.
constexpr std::size_t kVector3Bytes = sizeof(Vector3d);
constexpr std::size_t kCurveSampleBytes = 2 * sizeof(double);  // an entry of xs and of torques

boom::TendonSpec BendingTendon() {
  return {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 0.0};
}
boom::TendonSpec RollTendon(double turns) {
  return {boom::TendonRouting::kHelical, 0.0, turns, boom::Handedness::kRight, 0.0};
}

Curve ReportedCurve(const std::vector<CurvePoint>& points, CurveLayout layout) {
  Curve curve;
  for (const auto& column : layout) curve.columns.push_back(column.name);
  curve.rows.reserve(points.size());
  for (const auto& p : points) {
    std::vector<double> row;
    row.reserve(layout.size());
    for (const auto& column : layout) row.push_back(p.*column.field);
    curve.rows.push_back(std::move(row));
  }
  return curve;
}

ShapeCache::ShapeCache(const boom::BoomSpec& boom, boom::StaticsModel model,
                       boom::TendonSpec tendon, int elements, bool need_stations)
    : boom_(boom),
      model_(model),
      tendon_(tendon),
      elements_(elements),
      need_stations_(need_stations),
      options_(StaticsOptionsFor(boom, elements)) {
  if (!need_stations_) options_.backbone_samples_per_segment = 1;
}

const BentShape& ShapeCache::At(double tension) {
  if (before_first_use_) std::exchange(before_first_use_, {})();  // it calls At() itself
  const Shape* nearest = nullptr;
  for (const auto& s : shapes_) {
    if (s->tension_n == tension) return *s;  // the same grid or root point again
    if (s->statics.verdict.converged &&
        (nearest == nullptr ||
         std::abs(s->tension_n - tension) < std::abs(nearest->tension_n - tension)))
      nearest = s.get();
  }
  boom::StaticsLoad load;
  load.tendons.push_back(tendon_);
  load.tendons[0].tension_n = tension;
  auto shape = std::make_shared<Shape>();
  shape->tension_n = tension;
  shape->statics = boom::SolveStatics(boom_, load, model_, options_,
                                      nearest != nullptr ? &nearest->statics : nullptr);
  ++solves_;
  // MissionCheckSpec::Validate ran every rule these solves check: invalid input here is a bug,
  // never an "unreachable" verdict.
  if (shape->statics.verdict.message.rfind("invalid input", 0) == 0)
    throw std::logic_error("mission check: statics rejected its derived input: " +
                           shape->statics.verdict.message);
  if (shape->statics.verdict.converged && need_stations_) {
    // The strip geometry once per shape: every case's sun reuses it (boom 2, when bent, is
    // boom 0 turned by 180 deg: sail::BentPairLoads). The backbone and the stations it is made
    // of are not kept: a memo holds many shapes, and each is only read through its strips.
    sail::BentBoom b;
    b.boom = 0;
    b.stations_m = StationsFromBackbone(shape->statics.backbone_m, elements_);
    for (auto& p : b.stations_m) p = sail::BoomToSail(p, 0, +1.0);
    sail::BentBoomSidesInto(boom_.length_m, b, shape->boom0_sides);
    std::vector<Vector3d>().swap(shape->statics.backbone_m);
  }
  shapes_.push_back(std::move(shape));
  return *shapes_.back();
}

namespace {

// Bisects between the last solvable curve point and the first failed one for the largest
// actuation the statics solves (to x_tol) and adds it to the curve: a root below it is then
// bracketed however coarse the grid (e.g. max_tension_n far past the full-circle limit).
void FindLargestSolvable(const CaseEval& eval, double x_fail, double x_tol, CurveSamples& c) {
  double lo = c.xs.back(), hi = x_fail;
  std::optional<Sample> best;
  while (hi - lo > x_tol) {
    const double mid = 0.5 * (lo + hi);
    Sample s = eval(mid);
    if (s.ok) {
      lo = mid;
      best = std::move(s);
    } else {
      hi = mid;
    }
  }
  c.largest_solvable = lo;
  if (!best) return;
  if (best->point.torque_nm > c.max_torque) {
    c.max_torque = best->point.torque_nm;
    c.x_at_max = lo;
  }
  c.xs.push_back(lo);
  c.torques.push_back(best->point.torque_nm);
  c.points.insert(c.points.end() - 1, best->point);  // before the failed point
}

}  // namespace

CurveSamples SampleCurve(const CaseEval& eval, double x_max, int points, double x_tol) {
  CurveSamples c;
  for (int k = 0; k < points; ++k) {
    const double x = x_max * k / (points - 1);
    Sample s = eval(x);
    c.points.push_back(s.point);
    if (!s.ok) {
      c.fail_message = s.message;
      if (!c.xs.empty()) FindLargestSolvable(eval, x, x_tol, c);
      return c;
    }
    if (s.point.torque_nm > c.max_torque || k == 0) {
      c.max_torque = s.point.torque_nm;
      c.x_at_max = x;
    }
    c.xs.push_back(x);
    c.torques.push_back(s.point.torque_nm);
    if (k == 0) c.first = s;
  }
  return c;
}

std::shared_ptr<const CurveSamples> SharedCurve(const CaseEval& eval, double x_max, int points,
                                                double x_tol, double fn0) {
  auto sampled = SampleCurve(eval, x_max, points, x_tol);
  sampled.undeformed_normal_force_n = fn0;
  return std::make_shared<const CurveSamples>(std::move(sampled));
}

std::size_t CurveBytes(const CurveSamples& c) {
  return sizeof c + kCurveSampleBytes * c.xs.size() + sizeof(CurvePoint) * c.points.size();
}

std::size_t ShapeBytes(const BentShape& s) {
  std::size_t n = sizeof s + kVector3Bytes * s.statics.backbone_m.size();
  n += s.boom0_sides.Bytes() - sizeof s.boom0_sides;
  return n;
}

}  // namespace detail
}  // namespace cablessail::engine::mission
