// The mission check's run (see mission.hpp): its cases in order over one shared bending-shape
// cache, the curve memo, progress. The curve is in mission_curve.*, the root on it in
// mission_inversion.*, the cases in mission_cases.*, the inputs in mission_requirements.cpp.
#include "engine/sail/mission.hpp"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "engine/sail/mission_cases.hpp"
#include "engine/sail/mission_curve.hpp"

namespace cablessail::engine::mission {

using Eigen::Vector3d;

namespace {

// Progress: each case counts its curve's points plus this allowance for its root search and,
// where the statics fails below the limit, the bisection of the largest solvable actuation.
// An estimate, not a bound: Brent on the model took 3-5 evaluations per case in the example
// checks, interpolated roots take none, a bisection takes log2(grid step / tolerance). The
// fraction reported is capped below 1 until the run returns.
constexpr int kRootSearchTicks = 12;
constexpr double kProgressBeforeReturn = 0.99;  // 1 only when the result is there

std::string CaseKey(double sia_deg, double clock_deg, std::size_t booms) {
  std::ostringstream k;
  k << std::hexfloat << sia_deg << '/' << clock_deg << '/' << booms;
  return k.str();
}

}  // namespace

// A memo entry: each case's curve by its geometry, the solves the bending shapes took before any
// root was sought (so before anything the margin changes) and, once a second run of the key has
// asked for them, those shapes themselves. The first run of a key keeps its curves only: its
// shapes (~50 kB each, 21 a check) are read again only by a later run that solves (Brent, or a
// case geometry not yet on a curve), and most keys never come again (a sweep over the geometry);
// such a run makes them afresh, lazily, exactly as the first did, and keeps them.
struct MissionCurves {
  std::vector<std::shared_ptr<const detail::BentShape>> bending_prefix;
  int prefix_solves = 0;
  bool has_prefix = false;  // bending_prefix holds the shapes
  std::map<std::string, std::shared_ptr<const detail::CurveSamples>> pitch_yaw, roll;
  std::size_t bytes = 0;
};

namespace {

// The twist roll methods' curves the entry does not know yet, of all rows at once (the roll sail
// built once per twist for every row's sun).
void SampleUnknownTwistRollCurves(const MissionCheckSpec& spec,
                                  const std::vector<RequirementCase>& rows,
                                  const std::function<void()>& tick, MissionCurves& curves) {
  std::vector<const RequirementCase*> unknown_rows;
  std::vector<std::shared_ptr<const detail::CurveSamples>*> unknown;
  for (const auto& row : rows) {
    auto* curve = &curves.roll[CaseKey(row.sia_deg, 0.0, 4)];
    if (*curve || std::find(unknown.begin(), unknown.end(), curve) != unknown.end()) continue;
    unknown_rows.push_back(&row);
    unknown.push_back(curve);
  }
  if (!unknown.empty()) detail::SampleTwistRollCurves(spec, unknown_rows, tick, unknown);
}

std::size_t Bytes(const MissionCurves& curves) {  // the memo's size estimate
  std::size_t n = sizeof(MissionCurves);
  for (const auto& s : curves.bending_prefix) n += detail::ShapeBytes(*s);
  for (const auto* m : {&curves.pitch_yaw, &curves.roll})
    for (const auto& [k, c] : *m) n += k.size() + (c ? detail::CurveBytes(*c) : 0);
  return n;
}

}  // namespace

MissionMemo::MissionMemo(std::size_t max_bytes) : max_bytes_(max_bytes) {}
MissionMemo::~MissionMemo() = default;

std::shared_ptr<const MissionCurves> MissionMemo::Find(const std::string& key) {
  std::lock_guard lock(mutex_);
  const auto it = entries_.find(key);
  if (it == entries_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  it->second.last_use = ++clock_;
  return it->second.curves;
}

void MissionMemo::Put(const std::string& key, std::shared_ptr<const MissionCurves> curves) {
  std::lock_guard lock(mutex_);
  auto& e = entries_[key];
  bytes_ -= e.curves ? e.curves->bytes : 0;
  e.curves = std::move(curves);
  e.last_use = ++clock_;
  bytes_ += e.curves->bytes;
  // Least recently used first, never the entry just stored.
  while (bytes_ > max_bytes_ && entries_.size() > 1) {
    auto oldest = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->first != key &&
          (oldest == entries_.end() || it->second.last_use < oldest->second.last_use))
        oldest = it;
    }
    if (oldest == entries_.end()) break;
    bytes_ -= oldest->second.curves->bytes;
    entries_.erase(oldest);
  }
}

MissionMemo::Stats MissionMemo::stats() const {
  std::lock_guard lock(mutex_);
  return {hits_, misses_, entries_.size(), bytes_};
}

MissionCheckResult RunMissionCheck(const MissionCheckSpec& spec, const ProgressCallback& progress,
                                   MissionMemo* memo, const std::string& memo_key) {
  MissionCheckResult result;
  const double L = spec.boom.length_m;
  result.boom_length_m = L;
  result.sail_area_used_m2 = SailAreaFromBoomLength(L);
  if (const auto errors = spec.Validate(); !errors.empty()) {
    result.summary = "invalid spec: " + errors.front().path + " " + errors.front().message;
    return result;
  }
  std::vector<RequirementCase> rows = spec.requirements.cases;
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.sia_deg < b.sia_deg; });
  const auto py_cases = detail::PitchYawCases(spec, rows);
  const bool roll = spec.roll_method != RollMethod::kNone;
  const int per_case = spec.curve_points + kRootSearchTicks;
  const double total = static_cast<double>(per_case) * (py_cases.size() + (roll ? rows.size() : 0));
  double done = 0.0;
  const std::function<void()> tick = [&] {
    done += 1.0;
    if (progress && !progress(std::min(kProgressBeforeReturn, done / total))) throw Cancelled{};
  };
  const bool memoised = memo != nullptr && !memo_key.empty();
  const auto known = memoised ? memo->Find(memo_key) : nullptr;
  auto curves = std::make_shared<MissionCurves>(known ? *known : MissionCurves{});
  // Pitch/yaw: one direct tendon at 0 deg bends boom 0 (and 2) toward +z.
  detail::ShapeCache bending(spec.boom, spec.boom_model, detail::BendingTendon(), spec.elements,
                             true);
  const auto flat = BentSail(
      L, StationsFromBackbone({Vector3d::Zero(), L * Vector3d::UnitZ()}, spec.elements), {});
  // The shapes every root search warm-starts from: the tension grid (and the largest solvable
  // tension) in the order a curve visits them, made before any margin-dependent solve, with or
  // without a memo, so a memoised run gives the same numbers to the last bit.
  bool prefix_made = false;  // by this run
  const auto make_prefix = [&] {
    detail::SampleCurve(
        [&](double t) {
          detail::Sample s;
          s.ok = bending.At(t).statics.verdict.converged;
          return s;
        },
        spec.max_tension_n, spec.curve_points, spec.tension_tolerance_n);
    curves->prefix_solves = bending.solves();
    prefix_made = true;
  };
  if (curves->has_prefix)
    bending.Seed(curves->bending_prefix, curves->prefix_solves);
  else if (known)
    bending.BeforeFirstUse(make_prefix);  // a run whose curves are all known solves nothing
  else
    make_prefix();
  for (const auto& c : py_cases) {
    auto& curve = curves->pitch_yaw[CaseKey(c.sia_deg, c.clock_deg, c.booms.size())];
    result.pitch_yaw.push_back(detail::RunPitchYawCase(spec, c, bending, flat, tick, curve));
  }
  // Roll. The tendon method twists the boom with a helical tendon through the boom model (ccsub
  // by default: through the disk holes, straight between disks, as the hardware routes it); the
  // sail then follows a linear twist with that tip twist (as the trapezoid method). Its curves
  // depend on the twisting shapes' history, so they are not memoised.
  std::unique_ptr<detail::ShapeCache> twisting;
  if (spec.roll_method == RollMethod::kTendon)
    twisting = std::make_unique<detail::ShapeCache>(spec.boom, spec.boom_model,
                                                    detail::RollTendon(spec.roll_helical_turns),
                                                    spec.elements, false);
  if (roll && !twisting) SampleUnknownTwistRollCurves(spec, rows, tick, *curves);
  if (roll) {
    for (const auto& row : rows) {
      std::shared_ptr<const detail::CurveSamples> local;
      auto& curve = twisting ? local : curves->roll[CaseKey(row.sia_deg, 0.0, 4)];
      result.roll.push_back(detail::RunRollCase(spec, row, twisting.get(), tick, curve));
    }
  }
  // Solves as a run without the memo counts them: its prefix (made, seeded or, when not needed,
  // as the first run counted it) and whatever the root searches added.
  const bool prefix_counted = prefix_made || curves->has_prefix;
  result.statics_solves = (prefix_counted ? bending.solves() : curves->prefix_solves) +
                          (twisting ? twisting->solves() : 0);
  detail::BindCases(result);
  result.summary = detail::MissionSummary(spec, result);
  // The shapes are kept from the key's second run on (see MissionCurves).
  const bool keep_shapes = known && prefix_made;
  if (keep_shapes) {
    curves->bending_prefix.assign(bending.shapes().begin(),
                                  bending.shapes().begin() + curves->prefix_solves);
    curves->has_prefix = true;
  }
  if (memoised && (!known || keep_shapes || curves->pitch_yaw.size() != known->pitch_yaw.size() ||
                   curves->roll.size() != known->roll.size())) {
    curves->bytes = Bytes(*curves);
    memo->Put(memo_key, std::move(curves));
  }
  return result;
}

}  // namespace cablessail::engine::mission
