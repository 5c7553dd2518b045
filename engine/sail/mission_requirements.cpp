// The mission check's inputs (see mission.hpp): the thesis' requirement tables and their
// envelope, the spacecraft presets, the boom length from the sail area (Eq 2.3) and the spec's
// validation, which runs every rule the statics will check so none fails later as "unreachable".
#include <algorithm>
#include <cmath>
#include <string>

#include "engine/common/named_enum.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/mission_curve.hpp"

namespace cablessail::engine::mission {
namespace {

// The engine's bounds on sail strips per quadrant and points per curve (the kind's schema bounds
// them too, curve_points tighter, at 1001); the work budget bounds their product.
constexpr int kMaxElements = 100000;
constexpr int kMaxCurvePoints = 10001;
// The sun angles a case can have: at 90 deg SIA the sun is in the sail plane (no SRP torque).
constexpr double kMaxSiaDeg = 90.0;
constexpr double kMaxTwistDeg = 90.0;  // a boom twisted a quarter turn puts its sail edge-on
// Tendon roll: the helical tendon must make less than half a turn between two disks, else its
// straight run between disk holes passes the boom axis and the torsion reverses.
constexpr double kMaxTurnsPerDisk = 0.5;
// The largest sail: 2 L^2 (Eq 2.3) of the longest boom the schemas accept (common.json length_m
// <= 10 km), so a sail area never gives a boom the boom spec would refuse.
constexpr double kMaxBoomLengthM = 1.0e4;
constexpr double kMaxSailAreaM2 = 2.0 * kMaxBoomLengthM * kMaxBoomLengthM;

RequirementCase RequirementRow(double sia_deg, double roll_nm, double pitch_yaw_nm) {
  return {sia_deg, roll_nm, pitch_yaw_nm, ""};
}

std::optional<RequirementSet> ThesisTable(std::string_view set, bool sc) {
  RequirementSet r;
  r.name = std::string(set);
  if (set == "sbir_2022") {
    r.source =
        "Thesis Table 2.1, NASA requirements for attitude control (thesis ref. [21], SBIR 2022)";
    r.cases = sc ? std::vector<RequirementCase>{RequirementRow(0, 4.7e-6, 5.5e-4),
                                                RequirementRow(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{RequirementRow(0, 7.7e-5, 4.6e-3),
                                                RequirementRow(17, 6.4e-4, 4.7e-2)};
  } else if (set == "ecf_2022") {
    r.source =
        "Thesis Table 2.2, alternative NASA requirements (thesis ref. [22], ECF 2022): Solar "
        "Cruiser 0 deg in-plane 5.5e-5 N m (Table 2.1: 5.5e-4), Solar Polar Imager second case at "
        "35 deg SIA (Table 2.1: 17 deg)";
    r.cases = sc ? std::vector<RequirementCase>{RequirementRow(0, 4.7e-6, 5.5e-5),
                                                RequirementRow(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{RequirementRow(0, 7.7e-5, 4.6e-3),
                                                RequirementRow(35, 6.4e-4, 4.7e-2)};
  } else if (set == "combined") {
    r.source =
        "Thesis Table 2.3, combined requirements as printed: the more demanding of Tables 2.1 and "
        "2.2 entry by entry (not an envelope of their cases: see the set 'envelope')";
    r.cases = sc ? std::vector<RequirementCase>{RequirementRow(0, 4.7e-6, 5.5e-4),
                                                RequirementRow(35, 4.9e-5, 2.4e-3)}
                 : std::vector<RequirementCase>{RequirementRow(0, 7.7e-5, 4.6e-3),
                                                RequirementRow(35, 6.4e-4, 4.7e-2)};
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
  check(detail::BendingTendon(), "/max_tension_n");
  if (spec.roll_method == RollMethod::kTendon)
    check(detail::RollTendon(spec.roll_helical_turns), "/roll_helical_turns");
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

namespace {
constexpr NamedEnum<RollMethod, 4> kRollMethodNames({{{RollMethod::kNone, "none"},
                                                      {RollMethod::kSimplified, "simplified"},
                                                      {RollMethod::kTrapezoid, "trapezoid"},
                                                      {RollMethod::kTendon, "tendon"}}});
static_assert(kRollMethodNames.IsDense());
}  // namespace

std::string_view RollMethodName(RollMethod m) { return kRollMethodNames.Name(m); }

// Eq 2.3 inverted: the square sail whose diagonals are the four booms of length L (half a
// diagonal each) has area 2 L^2.
double SailAreaFromBoomLength(double boom_length_m) { return 2.0 * boom_length_m * boom_length_m; }

FieldErrors MissionCheckSpec::Validate() const {
  FieldErrors errors;
  AppendErrors(errors, "/spacecraft/boom", boom.Validate());
  if (!(nominal_sail_area_m2 > 0.0 && nominal_sail_area_m2 <= kMaxSailAreaM2))
    errors.push_back({"/spacecraft/sail_area_m2",
                      "must be > 0 and <= 2e8 (2 L^2, Eq 2.3, of the longest boom, 10 km)"});
  if (!(boom.length_m <= kMaxBoomLengthM))
    errors.push_back({"/spacecraft/boom/length_m", "must be <= 10000"});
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
    if (!(c.sia_deg >= 0.0 && c.sia_deg < kMaxSiaDeg))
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
  if (elements < 1 || elements > kMaxElements)
    errors.push_back({"/elements", "must be in [1, " + std::to_string(kMaxElements) + "]"});
  if (!(max_tension_n > 0.0) || !std::isfinite(max_tension_n))
    errors.push_back({"/max_tension_n", "must be > 0"});
  if (!(max_twist_deg > 0.0 && max_twist_deg < kMaxTwistDeg))
    errors.push_back({"/max_twist_deg", "must be > 0 and < 90"});
  if (curve_points < 2 || curve_points > kMaxCurvePoints)
    errors.push_back({"/curve_points", "must be in [2, " + std::to_string(kMaxCurvePoints) + "]"});
  if (!(tension_tolerance_n > 0.0)) errors.push_back({"/tension_tolerance_n", "must be > 0"});
  if (!(twist_tolerance_deg > 0.0)) errors.push_back({"/twist_tolerance_deg", "must be > 0"});
  if (roll_method == RollMethod::kTendon && boom.disk_count > 0 &&
      !(roll_helical_turns > 0.0 && roll_helical_turns < kMaxTurnsPerDisk * boom.disk_count))
    errors.push_back({"/roll_helical_turns",
                      "must be > 0 and below half a turn between two disks (< " +
                          std::to_string(kMaxTurnsPerDisk * boom.disk_count) +
                          " turns): beyond, the tendon's straight run between disk holes passes "
                          "the boom axis and the torsion reverses"});
  if (errors.empty()) AppendStaticsErrors(*this, errors);
  return errors;
}

}  // namespace cablessail::engine::mission
