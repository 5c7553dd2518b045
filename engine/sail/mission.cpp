#include "engine/sail/mission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "engine/common/roots.hpp"

namespace cablessail::engine::mission {

using Eigen::Vector3d;
constexpr double kDeg = std::numbers::pi / 180.0;

namespace {

RequirementCase Row(double sia_deg, double roll_nm, double pitch_yaw_nm) {
  return {sia_deg, roll_nm, pitch_yaw_nm, ""};
}

std::optional<RequirementSet> ThesisTable(std::string_view set, bool sc) {
  RequirementSet r;
  r.name = std::string(set);
  if (set == "sbir_2022") {
    r.source =
        "Thesis Table 2.1, NASA requirements for attitude control (thesis ref. [21], SBIR 2022)";
    r.cases = sc ? std::vector<RequirementCase>{Row(0, 4.7e-6, 5.5e-4), Row(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{Row(0, 7.7e-5, 4.6e-3), Row(17, 6.4e-4, 4.7e-2)};
  } else if (set == "ecf_2022") {
    r.source =
        "Thesis Table 2.2, alternative NASA requirements (thesis ref. [22], ECF 2022): Solar "
        "Cruiser 0 deg in-plane 5.5e-5 N m (Table 2.1: 5.5e-4), Solar Polar Imager second case at "
        "35 deg SIA (Table 2.1: 17 deg)";
    r.cases = sc ? std::vector<RequirementCase>{Row(0, 4.7e-6, 5.5e-5), Row(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{Row(0, 7.7e-5, 4.6e-3), Row(35, 6.4e-4, 4.7e-2)};
  } else if (set == "combined") {
    r.source =
        "Thesis Table 2.3, combined requirements as printed: the more demanding of Tables 2.1 and "
        "2.2 entry by entry (not an envelope of their cases: see the set 'envelope')";
    r.cases = sc ? std::vector<RequirementCase>{Row(0, 4.7e-6, 5.5e-4), Row(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{Row(0, 7.7e-5, 4.6e-3), Row(35, 6.4e-4, 4.7e-2)};
  } else {
    return std::nullopt;
  }
  for (auto& c : r.cases) c.from = r.name;
  return r;
}

// Every case of Tables 2.1 and 2.2; at a shared SIA the larger of each entry, from the set(s)
// whose row is that maximum (both sets if neither row is).
RequirementSet Envelope(bool sc) {
  RequirementSet r;
  r.name = "envelope";
  r.source =
      "Every case of Tables 2.1 (sbir_2022) and 2.2 (ecf_2022); at a shared SIA the larger of "
      "each entry. Each case names the set(s) it comes from (beyond the thesis, whose Table 2.3 "
      "combines entry by entry)";
  const RequirementSet sets[2] = {*ThesisTable("sbir_2022", sc), *ThesisTable("ecf_2022", sc)};
  for (const auto& set : sets)
    for (const auto& c : set.cases) {
      auto it = std::find_if(r.cases.begin(), r.cases.end(),
                             [&](const RequirementCase& e) { return e.sia_deg == c.sia_deg; });
      if (it == r.cases.end()) {
        r.cases.push_back(c);
        continue;
      }
      const bool same = c.roll_torque_nm == it->roll_torque_nm &&
                        c.pitch_yaw_torque_nm == it->pitch_yaw_torque_nm;
      const bool dominates = c.roll_torque_nm >= it->roll_torque_nm &&
                             c.pitch_yaw_torque_nm >= it->pitch_yaw_torque_nm;
      const bool dominated = c.roll_torque_nm <= it->roll_torque_nm &&
                             c.pitch_yaw_torque_nm <= it->pitch_yaw_torque_nm;
      if (same || !(dominates || dominated))
        it->from += ", " + c.from;
      else if (dominates)
        it->from = c.from;
      it->roll_torque_nm = std::max(it->roll_torque_nm, c.roll_torque_nm);
      it->pitch_yaw_torque_nm = std::max(it->pitch_yaw_torque_nm, c.pitch_yaw_torque_nm);
    }
  std::sort(r.cases.begin(), r.cases.end(),
            [](const auto& a, const auto& b) { return a.sia_deg < b.sia_deg; });
  return r;
}

}  // namespace

std::optional<RequirementSet> NamedRequirements(std::string_view set, std::string_view spacecraft) {
  const bool sc = spacecraft == "solar_cruiser", spi = spacecraft == "solar_polar_imager";
  if (!sc && !spi) return std::nullopt;
  if (set == "envelope") return Envelope(sc);
  return ThesisTable(set, sc);
}

const std::vector<SpacecraftPreset>& SpacecraftPresets() {
  static const auto& presets = *new const std::vector<SpacecraftPreset>{
      {"solar_cruiser", 1650.0, "solar_cruiser", "nea_scout_cp1", 0.15,
       "Thesis ch. 2: Solar Cruiser, 1650 m^2 sail (Table 2.1), TRAC booms (boom preset "
       "solar_cruiser), NEA Scout film (Table 2.6), 0.15 m spreader (Sec. 2.5.2)"},
      {"solar_polar_imager", 7000.0, "solar_polar_imager", "nea_scout_cp1", 0.60,
       "Thesis ch. 2: Solar Polar Imager, 7000 m^2 sail (Table 2.1), TRAC booms (boom preset "
       "solar_polar_imager), NEA Scout film (Table 2.6), 0.60 m spreader (Sec. 2.5.2)"}};
  return presets;
}

const SpacecraftPreset* FindSpacecraft(std::string_view name) {
  for (const auto& p : SpacecraftPresets())
    if (p.name == name) return &p;
  return nullptr;
}

MissionCheckSpec SpecForSpacecraft(std::string_view name) {
  const auto* p = FindSpacecraft(name);
  MissionCheckSpec s;
  s.spacecraft = std::string(name);
  s.nominal_sail_area_m2 = p->sail_area_m2;
  s.boom = boom::FindBoomPreset(p->boom_preset)->spec;
  s.boom.length_m = BoomLengthFromArea(p->sail_area_m2, true);
  s.spreader_length_m = p->spreader_length_m;
  s.srp.film = *sail::FindFilm(p->film);
  s.requirements = *NamedRequirements("combined", name);
  return s;
}

double BoomLengthFromArea(double area, bool rounded) {
  const double l = std::sqrt(area / 2.0);
  return rounded ? std::round(l) : l;
}

std::string_view RollMethodName(RollMethod m) {
  switch (m) {
    case RollMethod::kNone:
      return "none";
    case RollMethod::kSimplified:
      return "simplified";
    case RollMethod::kTrapezoid:
      return "trapezoid";
    case RollMethod::kTendon:
      return "tendon";
  }
  return "none";
}

namespace {

boom::TendonSpec BendingTendon() {
  return {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 0.0};
}
boom::TendonSpec RollTendon(double turns) {
  return {boom::TendonRouting::kHelical, 0.0, turns, boom::Handedness::kRight, 0.0};
}

// The statics the check will run, validated here so that none of them can fail as "invalid
// input" later and be reported as a physics verdict (paths mapped onto the mission spec).
void AppendStaticsErrors(const MissionCheckSpec& spec, FieldErrors& errors) {
  auto check = [&](const boom::TendonSpec& tendon, const char* tendon_path) {
    boom::StaticsLoad load;
    load.tendons.push_back(tendon);
    load.tendons[0].tension_n = spec.max_tension_n;
    for (const auto& e : boom::ValidateStatics(spec.boom, load, spec.boom_model,
                                               StaticsOptionsFor(spec.boom, spec.elements))) {
      if (e.path.rfind("/boom", 0) == 0)
        errors.push_back({"/spacecraft" + e.path, e.message});
      else if (e.path.rfind("/load/tendons/0", 0) == 0)
        errors.push_back({tendon_path, e.message});
      else
        errors.push_back({"/boom_model", e.path + " " + e.message});
    }
  };
  check(BendingTendon(), "/max_tension_n");
  if (spec.roll_method == RollMethod::kTendon)
    check(RollTendon(spec.roll_helical_turns), "/roll_helical_turns");
}

}  // namespace

FieldErrors MissionCheckSpec::Validate() const {
  FieldErrors errors;
  AppendErrors(errors, "/spacecraft/boom", boom.Validate());
  if (!(nominal_sail_area_m2 > 0.0)) errors.push_back({"/spacecraft/sail_area_m2", "must be > 0"});
  if (!(spreader_length_m > 0.0)) {
    errors.push_back({"/spacecraft/spreader_length_m", "must be > 0"});
  } else if (boom.length_m > 0.0 && !(spreader_length_m < boom.length_m)) {
    errors.push_back({"/spacecraft/spreader_length_m", "must be shorter than the boom"});
  }
  AppendErrors(errors, "", srp.Validate());
  if (requirements.cases.empty())
    errors.push_back({"/requirements/cases", "must have at least one case"});
  for (size_t i = 0; i < requirements.cases.size(); ++i) {
    const auto& c = requirements.cases[i];
    const std::string p = "/requirements/cases/" + std::to_string(i);
    if (!(c.sia_deg >= 0.0 && c.sia_deg < 90.0))
      errors.push_back({p + "/sia_deg", "must be >= 0 and < 90"});
    if (!(c.roll_torque_nm >= 0.0) || !std::isfinite(c.roll_torque_nm))
      errors.push_back({p + "/roll_torque_nm", "must be >= 0"});
    if (!(c.pitch_yaw_torque_nm >= 0.0) || !std::isfinite(c.pitch_yaw_torque_nm))
      errors.push_back({p + "/pitch_yaw_torque_nm", "must be >= 0"});
    for (size_t j = 0; j < i; ++j)
      if (requirements.cases[j].sia_deg == c.sia_deg)
        errors.push_back({p + "/sia_deg", "repeats the SIA of case " + std::to_string(j)});
  }
  if (!(margin > 0.0) || !std::isfinite(margin)) errors.push_back({"/margin", "must be > 0"});
  if (elements < 1 || elements > 100000) errors.push_back({"/elements", "must be in [1, 100000]"});
  if (!(max_tension_n > 0.0) || !std::isfinite(max_tension_n))
    errors.push_back({"/max_tension_n", "must be > 0"});
  if (!(max_twist_deg > 0.0 && max_twist_deg < 90.0))
    errors.push_back({"/max_twist_deg", "must be > 0 and < 90"});
  if (curve_points < 2 || curve_points > 10001)
    errors.push_back({"/curve_points", "must be in [2, 10001]"});
  if (!(tension_tolerance_n > 0.0)) errors.push_back({"/tension_tolerance_n", "must be > 0"});
  if (!(twist_tolerance_deg > 0.0)) errors.push_back({"/twist_tolerance_deg", "must be > 0"});
  if (roll_method == RollMethod::kTendon && boom.disk_count > 0 &&
      !(roll_helical_turns > 0.0 && roll_helical_turns < 0.5 * boom.disk_count))
    errors.push_back({"/roll_helical_turns",
                      "must be > 0 and below half a turn between two disks (< " +
                          std::to_string(0.5 * boom.disk_count) +
                          " turns): beyond, the tendon's straight run between disk holes passes "
                          "the boom axis and the torsion reverses"});
  if (errors.empty()) AppendStaticsErrors(*this, errors);
  return errors;
}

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

namespace {

std::string SiaName(double sia_deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "sia%g", sia_deg);
  return buf;
}

}  // namespace

// A bent boom at one tension: the statics result, the sail stations along it and the two booms
// it stands for in the sail frame. Immutable once made (a memo may share it between runs).
struct BentShape {
  double tension_n = 0.0;
  boom::StaticsResult statics;
  std::vector<Vector3d> stations;          // boom frame
  std::vector<sail::BentBoom> sail_booms;  // booms 0 and 2 in the sail frame
};

namespace {

// Statics results by tension, each solve warm-started from the cached tension nearest to it.
class ShapeCache {
 public:
  using Shape = BentShape;

  ShapeCache(const boom::BoomSpec& boom, boom::StaticsModel model, boom::TendonSpec tendon,
             int elements, bool need_stations)
      : boom_(boom),
        model_(model),
        tendon_(tendon),
        elements_(elements),
        need_stations_(need_stations),
        options_(StaticsOptionsFor(boom, elements)) {
    if (!need_stations_) options_.backbone_samples_per_segment = 1;
  }

  // Starts from shapes another run made in the same order (a memo's prefix): every later solve
  // then sees the same warm starts as if this run had made them itself.
  void Seed(const std::vector<std::shared_ptr<const Shape>>& prefix, int solves) {
    shapes_ = prefix;
    solves_ = solves;
  }
  const std::vector<std::shared_ptr<const Shape>>& shapes() const { return shapes_; }

  const Shape& At(double tension) {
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
      shape->stations = StationsFromBackbone(shape->statics.backbone_m, elements_);
      for (int j : {0, 2}) {
        sail::BentBoom b;
        b.boom = j;
        b.stations_m.reserve(shape->stations.size());
        for (const auto& p : shape->stations) b.stations_m.push_back(sail::BoomToSail(p, j, +1.0));
        shape->sail_booms.push_back(std::move(b));
      }
    }
    shapes_.push_back(std::move(shape));
    return *shapes_.back();
  }

  int solves() const { return solves_; }

 private:
  boom::BoomSpec boom_;
  boom::StaticsModel model_;
  boom::TendonSpec tendon_;
  int elements_;
  bool need_stations_;
  boom::StaticsOptions options_;
  std::vector<std::shared_ptr<const Shape>> shapes_;
  int solves_ = 0;
};

struct EvalFailure {
  std::string message;
};

}  // namespace

// One point of a case's curve (outside the anonymous namespace: CurveSamples below, which the
// memo in mission.hpp names, holds one).
struct Sample {
  bool ok = true;
  double torque_nm = 0.0;
  std::vector<double> row;  // the curve row (actuation first)
  std::string message;
};

// What a case's curve is before any target is applied: the samples on the grid (and the largest
// solvable actuation when the statics fails below the limit). Depends on the boom, the sail, the
// sun and the grid, not on the margin or the requirement: a memo can share it between runs.
struct CurveSamples {
  std::vector<std::vector<double>> rows;  // as reported, failed point included
  std::vector<double> xs, torques;        // the solvable points, in order
  Sample first;                           // at zero actuation
  std::optional<double> largest_solvable;
  std::string fail_message;  // the statics' message at the first failed point
  double max_torque = 0.0, x_at_max = 0.0;
  double undeformed_normal_force_n = 0.0;  // the case's Fn0, the loss column's reference
};

namespace {

struct Inversion {
  bool reachable = false;
  double x = 0.0;
  Sample at_x;
  Verdict verdict;
  double max_torque = 0.0, x_at_max = 0.0;
  std::optional<double> largest_solvable;  // set when the statics fails below the limit
  std::vector<std::vector<double>> rows;
  bool interpolated = false;  // the root from the curve's interpolant, not the model
};

// Bisects between the last solvable curve point and the first failed one for the largest
// actuation the statics solves (to x_tol) and adds it to the curve: a root below it is then
// bracketed however coarse the grid (e.g. max_tension_n far past the full-circle limit).
void FindLargestSolvable(const std::function<Sample(double)>& eval, double x_fail, double x_tol,
                         CurveSamples& c) {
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
  if (best->torque_nm > c.max_torque) {
    c.max_torque = best->torque_nm;
    c.x_at_max = lo;
  }
  c.xs.push_back(lo);
  c.torques.push_back(best->torque_nm);
  c.rows.insert(c.rows.end() - 1, best->row);  // before the failed point
}

// The curve on [0, x_max] up to the first actuation the statics cannot solve, then the largest
// solvable actuation below that one.
CurveSamples SampleCurve(const std::function<Sample(double)>& eval, double x_max, int points,
                         double x_tol) {
  CurveSamples c;
  for (int k = 0; k < points; ++k) {
    const double x = x_max * k / (points - 1);
    Sample s = eval(x);
    c.rows.push_back(s.row);
    if (!s.ok) {
      c.fail_message = s.message;
      if (!c.xs.empty()) FindLargestSolvable(eval, x, x_tol, c);
      return c;
    }
    if (s.torque_nm > c.max_torque || k == 0) {
      c.max_torque = s.torque_nm;
      c.x_at_max = x;
    }
    c.xs.push_back(x);
    c.torques.push_back(s.torque_nm);
    if (k == 0) c.first = s;
  }
  return c;
}

// A case's curve for the memo, with its undeformed normal force (the loss column's reference).
std::shared_ptr<const CurveSamples> SharedCurve(const std::function<Sample(double)>& eval,
                                                double x_max, int points, double x_tol,
                                                double fn0) {
  auto sampled = SampleCurve(eval, x_max, points, x_tol);
  sampled.undeformed_normal_force_n = fn0;
  return std::make_shared<const CurveSamples>(std::move(sampled));
}

std::string LargestSolvableNote(const Inversion& inv, const CurveSamples& c) {
  std::ostringstream m;
  m << "largest solvable actuation " << *inv.largest_solvable
    << " (statics fails above it: " << c.fail_message << ")";
  return m.str();
}

// The Lagrange polynomial through nodes xs[lo, lo + n) in barycentric form (Berrut & Trefethen,
// SIAM Review 46, 2004): stable for the few unevenly spaced nodes it gets here.
class LocalInterpolant {
 public:
  LocalInterpolant(const std::vector<double>& xs, size_t lo, size_t n)
      : x_(xs.begin() + lo, xs.begin() + lo + n), w_(n, 1.0), lo_(lo) {
    for (size_t j = 0; j < n; ++j)
      for (size_t m = 0; m < n; ++m)
        if (m != j) w_[j] /= x_[j] - x_[m];
  }
  // The polynomial through (xs[lo + j], ys[lo + j]) at z.
  double operator()(const std::vector<double>& ys, double z) const {
    double num = 0.0, den = 0.0;
    for (size_t j = 0; j < x_.size(); ++j) {
      if (z == x_[j]) return ys[lo_ + j];
      const double t = w_[j] / (z - x_[j]);
      num += t * ys[lo_ + j];
      den += t;
    }
    return num / den;
  }

 private:
  std::vector<double> x_, w_;
  size_t lo_;
};

constexpr size_t kInterpolationNodes = 8;  // degree 7, checked against degree 6

// The first crossing of torque = target in the curve's bracket [xs[k-1], xs[k]], solved on the
// local interpolants of the curve (no model evaluation). Accepted when the degree-7 and degree-6
// roots agree to a tenth of x_tol: the root, the row at it and the verdict go into `out`. False
// otherwise (too few points, a curve that is not smooth there), and the caller runs Brent.
bool InvertOnTheCurve(const CurveSamples& c, size_t k, double target, double x_tol,
                      Inversion& out) {
  const size_t n = kInterpolationNodes, count = c.xs.size();
  if (count < n) return false;
  auto window = [&](size_t nodes) {
    const size_t centred = k - 1 >= (nodes - 2) / 2 ? k - 1 - (nodes - 2) / 2 : 0;
    return std::min(centred, count - nodes);
  };
  auto root_of = [&](const LocalInterpolant& p) {
    const double span = c.xs[k] - c.xs[k - 1];
    return FindRootBrent([&](double x) { return p(c.torques, x) - target; }, c.xs[k - 1], c.xs[k],
                         c.torques[k - 1] - target, c.torques[k] - target, 1e-13 * span);
  };
  const LocalInterpolant fine(c.xs, window(n), n), coarse(c.xs, window(n - 1), n - 1);
  const auto x_fine = root_of(fine), x_coarse = root_of(coarse);
  const double estimate = std::abs(x_fine.x - x_coarse.x);
  if (!x_fine.converged || !x_coarse.converged || !(estimate <= 0.1 * x_tol)) return false;
  out.reachable = out.interpolated = true;
  out.x = x_fine.x;
  // The row's columns at the root by the same polynomial (the actuation is exact by construction).
  const size_t columns = c.rows.front().size();
  std::vector<double> column(count);
  out.at_x.row.assign(columns, 0.0);
  out.at_x.row[0] = out.x;
  for (size_t j = 1; j < columns; ++j) {
    for (size_t i = 0; i < count; ++i) column[i] = c.rows[i][j];
    out.at_x.row[j] = fine(column, out.x);
  }
  out.at_x.torque_nm = fine(c.torques, out.x);
  std::ostringstream m;
  m << "interpolated: degree-" << n - 1 << " polynomial through the " << n
    << " curve points around the crossing; its root is within " << estimate << " of the degree-"
    << n - 2 << " one (accepted below " << 0.1 * x_tol << ")";
  out.verdict = {true, 0, std::abs(fine(c.torques, x_coarse.x) - target), m.str()};
  return true;
}

// The first bracket of torque(x) = target on the sampled curve, solved on the curve (auto, when
// accurate) or by Brent on the model.
Inversion Invert(const CurveSamples& c, const std::function<Sample(double)>& eval, double target,
                 double x_tol, RootFinding method) {
  Inversion out;
  out.rows = c.rows;
  out.max_torque = c.max_torque;
  out.x_at_max = c.x_at_max;
  out.largest_solvable = c.largest_solvable;
  out.at_x = c.first;
  if (c.xs.empty()) {
    out.verdict.converged = false;
    out.verdict.message = "unreachable: the statics fails at zero actuation: " + c.fail_message;
    return out;
  }
  if (target <= 0.0) {
    out.reachable = true;
    out.x = 0.0;
    out.verdict = {true, 0, 0.0, "no torque required"};
    return out;
  }
  size_t k = 1;
  while (k < c.torques.size() && c.torques[k] - target < 0.0) ++k;
  const std::string note = out.largest_solvable ? "; " + LargestSolvableNote(out, c) : "";
  if (k >= c.torques.size()) {
    out.verdict.converged = false;  // no actuation up to the limit gives the torque
    std::ostringstream m;
    m << "unreachable: largest torque " << out.max_torque << " N m at " << out.x_at_max
      << " is below the required " << target << " N m" << note;
    out.verdict.message = m.str();
    return out;
  }
  if (method == RootFinding::kAuto && InvertOnTheCurve(c, k, target, x_tol, out)) {
    out.verdict.message += note;
    return out;
  }
  Sample last;
  try {
    const auto root = FindRootBrent(
        [&](double x) {
          last = eval(x);
          if (!last.ok) throw EvalFailure{last.message};
          return last.torque_nm - target;
        },
        c.xs[k - 1], c.xs[k], c.torques[k - 1] - target, c.torques[k] - target, x_tol);
    out.verdict.converged = root.converged;
    out.verdict.iterations = root.evaluations;
    out.verdict.residual = std::abs(root.fx);
    out.verdict.message = root.message + note;
    out.reachable = root.converged;
    out.x = root.x;
    out.at_x = eval(root.x);  // cached shape: no new solve for pitch/yaw
  } catch (const EvalFailure& f) {
    out.verdict.converged = false;
    out.verdict.message = "statics failed during root finding: " + f.message + note;
  }
  return out;
}

double LossPct(double fn, double fn0) { return fn0 != 0.0 ? 100.0 * (1.0 - fn / fn0) : 0.0; }

struct PyCase {
  std::string name;
  double sia_deg, clock_deg;
  std::vector<int> booms;
  double requirement;
  std::string from;
};

std::string From(const MissionCheckSpec& spec, const RequirementCase& c) {
  return c.from.empty() ? spec.requirements.name : c.from;
}

// The pitch/yaw cases of the requirement rows (sorted by SIA), as in mission.hpp.
std::vector<PyCase> PitchYawCases(const MissionCheckSpec& spec,
                                  const std::vector<RequirementCase>& rows) {
  std::vector<PyCase> cases;
  for (const auto& r : rows) {
    if (r.sia_deg == 0.0) {
      cases.push_back({SiaName(0), 0.0, 0.0, {0}, r.pitch_yaw_torque_nm, From(spec, r)});
      continue;
    }
    if (spec.control == Control::kAttitude)
      cases.push_back({SiaName(r.sia_deg) + "_clock90",
                       r.sia_deg,
                       90.0,
                       {0},
                       r.pitch_yaw_torque_nm,
                       From(spec, r)});
    cases.push_back({SiaName(r.sia_deg) + "_clock0",
                     r.sia_deg,
                     0.0,
                     {0, 2},
                     r.pitch_yaw_torque_nm,
                     From(spec, r)});
  }
  return cases;
}

// One pitch/yaw case: the torque about the in-plane axis normal to boom 0 vs tension, inverted.
// `curve`: the case's memoised curve, or empty to sample it here (and leave it there for the memo).
PitchYawResult RunPitchYawCase(const MissionCheckSpec& spec, const PyCase& c, ShapeCache& bending,
                               const std::vector<sail::SailElement>& flat,
                               const std::function<void()>& tick,
                               std::shared_ptr<const CurveSamples>& curve) {
  const double L = spec.boom.length_m;
  PitchYawResult r;
  r.name = c.name;
  r.sia_deg = c.sia_deg;
  r.clock_deg = c.clock_deg;
  r.booms_bent = static_cast<int>(c.booms.size());
  r.requirement_nm = c.requirement;
  r.requirement_source = c.from;
  r.required_torque_nm = spec.margin * c.requirement;
  const Vector3d sun = sail::SunDirection(c.sia_deg * kDeg, c.clock_deg * kDeg, 0);
  const Vector3d axis = sail::BoomNormal(0);
  const double fn0 = curve ? curve->undeformed_normal_force_n
                           : sail::ComputeLoads(flat, spec.srp, sun).normal_force_n;
  r.undeformed_normal_force_n = fn0;
  auto eval = [&](double tension) {
    Sample s;
    const auto& shape = bending.At(tension);
    tick();
    if (!shape.statics.verdict.converged) {
      s.ok = false;
      s.message = shape.statics.verdict.message;
      const double nan = std::nan("");
      s.row = {tension, nan, nan, nan, nan, nan};
      return s;
    }
    std::vector<const sail::BentBoom*> bent = {&shape.sail_booms[0]};
    if (c.booms.size() == 2) bent.push_back(&shape.sail_booms[1]);
    const auto loads = sail::BentSailLoads(L, bent, spec.srp, sun);
    s.torque_nm = std::abs(loads.torque_nm.dot(axis));
    s.row = {tension,
             s.torque_nm,
             shape.statics.tendon_displacement_m[0],
             shape.statics.tip_deflection_m,
             loads.normal_force_n,
             LossPct(loads.normal_force_n, fn0)};
    return s;
  };
  if (!curve) {
    curve = SharedCurve(eval, spec.max_tension_n, spec.curve_points, spec.tension_tolerance_n, fn0);
  }
  auto inv =
      Invert(*curve, eval, r.required_torque_nm, spec.tension_tolerance_n, spec.root_finding);
  r.interpolated = inv.interpolated;
  r.reachable = inv.reachable;
  r.verdict = inv.verdict;
  r.max_torque_found_nm = inv.max_torque;
  r.tension_at_max_torque_n = inv.x_at_max;
  r.largest_solvable_actuation = inv.largest_solvable;
  r.curve.columns = {"tension_n",           "torque_nm",      "cable_displacement_m",
                     "boom_displacement_m", "normal_force_n", "normal_force_loss_pct"};
  r.curve.rows = std::move(inv.rows);
  if (inv.reachable) {
    r.required_tension_n = inv.x;
    r.cable_displacement_m = inv.at_x.row[2];
    r.boom_displacement_m = inv.at_x.row[3];
    r.normal_force_n = inv.at_x.row[4];
    r.normal_force_loss_pct = inv.at_x.row[5];
  }
  return r;
}

// One roll case: the torque about z vs twist (or vs tendon tension through `twisting`), inverted.
RollResult RunRollCase(const MissionCheckSpec& spec, const RequirementCase& row,
                       ShapeCache* twisting, const std::function<void()>& tick,
                       std::shared_ptr<const CurveSamples>& curve) {
  const double L = spec.boom.length_m;
  RollResult r;
  r.name = SiaName(row.sia_deg);
  r.sia_deg = row.sia_deg;
  r.clock_deg = 0.0;
  r.method = spec.roll_method;
  r.requirement_nm = row.roll_torque_nm;
  r.requirement_source = From(spec, row);
  r.required_torque_nm = spec.margin * row.roll_torque_nm;
  const Vector3d sun = sail::SunDirection(row.sia_deg * kDeg, 0.0, 0);
  auto loads_at = [&](double twist_rad) {
    return spec.roll_method == RollMethod::kSimplified
               ? sail::ComputeLoads(
                     sail::SimplifiedRollElements(L, spec.spreader_length_m, twist_rad), spec.srp,
                     sun)
               : sail::TrapezoidRollLoads(L, spec.spreader_length_m, twist_rad, spec.elements,
                                          spec.srp, sun);
  };
  const double fn0 = curve ? curve->undeformed_normal_force_n : loads_at(0.0).normal_force_n;
  r.undeformed_normal_force_n = fn0;
  const bool tendon = spec.roll_method == RollMethod::kTendon;
  auto eval = [&](double x) {
    Sample s;
    double twist = x * kDeg;
    if (tendon) {
      const auto& shape = twisting->At(x);
      if (!shape.statics.verdict.converged) {
        tick();
        const double nan = std::nan("");
        s.ok = false;
        s.message = shape.statics.verdict.message;
        s.row = {x, nan, nan, nan, nan};
        return s;
      }
      twist = std::abs(shape.statics.tip_twist_rad);
    }
    tick();
    const auto loads = loads_at(twist);
    s.torque_nm = std::abs(loads.torque_nm.z());
    s.row = {x, s.torque_nm, loads.normal_force_n, LossPct(loads.normal_force_n, fn0)};
    if (tendon) s.row.insert(s.row.begin() + 1, twist / kDeg);
    return s;
  };
  const double x_max = tendon ? spec.max_tension_n : spec.max_twist_deg;
  const double x_tol = tendon ? spec.tension_tolerance_n : spec.twist_tolerance_deg;
  if (!curve) {
    curve = SharedCurve(eval, x_max, spec.curve_points, x_tol, fn0);
  }
  auto inv = Invert(*curve, eval, r.required_torque_nm, x_tol, spec.root_finding);
  r.interpolated = inv.interpolated;
  r.reachable = inv.reachable;
  r.verdict = inv.verdict;
  r.max_torque_found_nm = inv.max_torque;
  r.actuation_at_max_torque = inv.x_at_max;
  r.largest_solvable_actuation = inv.largest_solvable;
  r.curve.columns = tendon ? std::vector<std::string>{"tension_n", "twist_deg", "torque_nm",
                                                      "normal_force_n", "normal_force_loss_pct"}
                           : std::vector<std::string>{"twist_deg", "torque_nm", "normal_force_n",
                                                      "normal_force_loss_pct"};
  r.curve.rows = std::move(inv.rows);
  if (inv.reachable) {
    const auto& a = inv.at_x.row;
    const size_t off = tendon ? 1 : 0;
    if (tendon) {
      r.required_tension_n = inv.x;
      r.required_twist_deg = a[1];
    } else {
      r.required_twist_deg = inv.x;
    }
    r.normal_force_n = a[2 + off];
    r.normal_force_loss_pct = a[3 + off];
  }
  return r;
}

// Binding cases (an unreachable case binds; else the largest required actuation) and pass/fail.
void Bind(MissionCheckResult& result) {
  auto binding = [](const auto& cases, auto actuation) {
    int best = -1;
    for (size_t i = 0; i < cases.size(); ++i) {
      if (!cases[i].reachable) return static_cast<int>(i);
      if (best < 0 || actuation(cases[i]) > actuation(cases[best])) best = static_cast<int>(i);
    }
    return best;
  };
  result.binding_pitch_yaw =
      binding(result.pitch_yaw, [](const PitchYawResult& r) { return *r.required_tension_n; });
  result.binding_roll = binding(result.roll, [](const RollResult& r) {
    return r.required_tension_n ? *r.required_tension_n : *r.required_twist_deg;
  });
  bool pass = true;
  for (const auto& r : result.pitch_yaw) pass = pass && r.reachable;
  for (const auto& r : result.roll) pass = pass && r.reachable;
  result.pass = pass;
}

std::string Summary(const MissionCheckSpec& spec, const MissionCheckResult& result) {
  std::ostringstream s;
  s.precision(4);
  s << spec.spacecraft << " " << (spec.control == Control::kAttitude ? "attitude" : "stabilization")
    << " (" << spec.requirements.name << ", " << spec.margin
    << "x): " << (result.pass ? "pass" : "fail");
  if (result.binding_pitch_yaw >= 0) {
    const auto& b = result.pitch_yaw[result.binding_pitch_yaw];
    s << "; pitch/yaw binds at " << b.name << " (" << b.requirement_source << ")";
    if (b.reachable) {
      s << ": " << *b.required_tension_n << " N, cable " << *b.cable_displacement_m * 1000
        << " mm, boom " << *b.boom_displacement_m << " m, thrust loss " << *b.normal_force_loss_pct
        << " %";
    } else {
      s << ": unreachable (max " << b.max_torque_found_nm << " of " << b.required_torque_nm
        << " N m up to " << spec.max_tension_n << " N)";
    }
  }
  if (result.binding_roll >= 0) {
    const auto& b = result.roll[result.binding_roll];
    s << "; roll (" << RollMethodName(b.method) << ") binds at " << b.name << " ("
      << b.requirement_source << ")";
    if (b.reachable) {
      s << ": " << *b.required_twist_deg << " deg";
      if (b.required_tension_n) s << " at " << *b.required_tension_n << " N";
    } else {
      s << ": unreachable (max " << b.max_torque_found_nm << " of " << b.required_torque_nm
        << " N m)";
    }
  }
  s << "; sail area used " << result.sail_area_used_m2 << " m^2 (L = " << spec.boom.length_m
    << " m)";
  return s.str();
}

}  // namespace

// A memo entry: the bending shapes as they stood after the first pitch/yaw curve (before any root
// was sought, so before anything the margin changes) and each case's curve by its geometry.
struct MissionCurves {
  std::vector<std::shared_ptr<const BentShape>> bending_prefix;
  int prefix_solves = 0;
  bool has_prefix = false;
  std::map<std::string, std::shared_ptr<const CurveSamples>> pitch_yaw, roll;
  std::size_t bytes = 0;
};

namespace {

std::string CaseKey(double sia_deg, double clock_deg, std::size_t booms) {
  std::ostringstream k;
  k << std::hexfloat << sia_deg << '/' << clock_deg << '/' << booms;
  return k.str();
}

std::size_t CurveBytes(const CurveSamples& c) {
  std::size_t n = sizeof c + 16 * (c.xs.size() + c.torques.size());
  for (const auto& r : c.rows) n += 8 * r.size() + 32;
  return n;
}

std::size_t ShapeBytes(const BentShape& s) {
  std::size_t n = sizeof s + 24 * (s.statics.backbone_m.size() + s.stations.size());
  for (const auto& b : s.sail_booms) n += 24 * b.stations_m.size();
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
  result.sail_area_used_m2 = 2.0 * L * L;
  if (const auto errors = spec.Validate(); !errors.empty()) {
    result.summary = "invalid spec: " + errors.front().path + " " + errors.front().message;
    return result;
  }
  std::vector<RequirementCase> rows = spec.requirements.cases;
  std::sort(rows.begin(), rows.end(),
            [](const auto& a, const auto& b) { return a.sia_deg < b.sia_deg; });
  const auto py_cases = PitchYawCases(spec, rows);
  const bool roll = spec.roll_method != RollMethod::kNone;
  const int per_case = spec.curve_points + 12;
  const double total = static_cast<double>(per_case) * (py_cases.size() + (roll ? rows.size() : 0));
  double done = 0.0;
  const std::function<void()> tick = [&] {
    done += 1.0;
    if (progress && !progress(std::min(0.99, done / total))) throw Cancelled{};
  };
  const bool memoised = memo != nullptr && !memo_key.empty();
  const auto known = memoised ? memo->Find(memo_key) : nullptr;
  auto curves = std::make_shared<MissionCurves>(known ? *known : MissionCurves{});
  // Pitch/yaw: one direct tendon at 0 deg bends boom 0 (and 2) toward +z.
  ShapeCache bending(spec.boom, spec.boom_model, BendingTendon(), spec.elements, true);
  if (curves->has_prefix) bending.Seed(curves->bending_prefix, curves->prefix_solves);
  const auto flat = BentSail(
      L, StationsFromBackbone({Vector3d::Zero(), L * Vector3d::UnitZ()}, spec.elements), {});
  if (!curves->has_prefix) {
    // The shapes every root search warm-starts from: the tension grid (and the largest solvable
    // tension) in the order a curve visits them, made before any margin-dependent solve, with
    // or without a memo, so a memoised run gives the same numbers to the last bit.
    SampleCurve(
        [&](double t) {
          Sample s;
          s.ok = bending.At(t).statics.verdict.converged;
          return s;
        },
        spec.max_tension_n, spec.curve_points, spec.tension_tolerance_n);
    curves->bending_prefix = bending.shapes();
    curves->prefix_solves = bending.solves();
    curves->has_prefix = true;
  }
  for (const auto& c : py_cases) {
    auto& curve = curves->pitch_yaw[CaseKey(c.sia_deg, c.clock_deg, c.booms.size())];
    result.pitch_yaw.push_back(RunPitchYawCase(spec, c, bending, flat, tick, curve));
  }
  // Roll. The tendon method twists the boom with a helical tendon through the boom model (ccsub
  // by default: through the disk holes, straight between disks, as the hardware routes it); the
  // sail then follows a linear twist with that tip twist (as the trapezoid method). Its curves
  // depend on the twisting shapes' history, so they are not memoised.
  std::unique_ptr<ShapeCache> twisting;
  if (spec.roll_method == RollMethod::kTendon)
    twisting = std::make_unique<ShapeCache>(
        spec.boom, spec.boom_model, RollTendon(spec.roll_helical_turns), spec.elements, false);
  if (roll) {
    for (const auto& row : rows) {
      std::shared_ptr<const CurveSamples> local;
      auto& curve = twisting ? local : curves->roll[CaseKey(row.sia_deg, 0.0, 4)];
      result.roll.push_back(RunRollCase(spec, row, twisting.get(), tick, curve));
    }
  }
  result.statics_solves = bending.solves() + (twisting ? twisting->solves() : 0);
  Bind(result);
  result.summary = Summary(spec, result);
  if (memoised && (!known || curves->pitch_yaw.size() != known->pitch_yaw.size() ||
                   curves->roll.size() != known->roll.size())) {
    curves->bytes = sizeof(MissionCurves);
    for (const auto& s : curves->bending_prefix) curves->bytes += ShapeBytes(*s);
    for (const auto* m : {&curves->pitch_yaw, &curves->roll})
      for (const auto& [k, c] : *m) curves->bytes += k.size() + (c ? CurveBytes(*c) : 0);
    memo->Put(memo_key, std::move(curves));
  }
  return result;
}

}  // namespace cablessail::engine::mission
