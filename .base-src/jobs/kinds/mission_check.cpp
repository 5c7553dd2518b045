// Kind mission_check: can cable-bent and cable-twisted booms give margin x NASA's attitude-control
// torque (thesis ch. 2, Tables 2.7-2.10)? JSON <-> engine::mission::MissionCheckSpec; the physics
// is engine/sail/mission.hpp (RunMissionCheck).
//
// Normalisation expands every name into the numbers used (spacecraft preset -> sail area, boom,
// film, spreader; film preset -> coefficients; requirement set -> its table with provenance; the
// boom length from the area by Eq 2.3, rounded or exact), keeping the names for provenance.
#include <cmath>
#include <sstream>

#include "engine/sail/mission.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace mission = engine::mission;
namespace sail = engine::sail;

json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json OptionalNum(const std::optional<double>& v) { return v ? Num(*v) : json(nullptr); }
// Largest torque found up to the actuation limit over the (unmargined) requirement.
json MarginAtLimit(double max_torque, double requirement) {
  return requirement > 0 ? Num(max_torque / requirement) : json(nullptr);
}

json FilmToJson(const sail::Film& f) {
  return {{"name", f.name}, {"r", f.r},   {"s", f.s},   {"bf", f.bf},
          {"bb", f.bb},     {"ef", f.ef}, {"eb", f.eb}, {"source", f.source}};
}

sail::Film FilmFromJson(const json& j) {
  sail::Film f;
  f.name = j.value("name", "custom");
  f.r = j["r"];
  f.s = j["s"];
  f.bf = j["bf"];
  f.bb = j["bb"];
  f.ef = j["ef"];
  f.eb = j["eb"];
  f.source = j.value("source", "");
  return f;
}

std::string PresetNames() {
  std::string names;
  for (const auto& p : mission::SpacecraftPresets()) names += (names.empty() ? "" : ", ") + p.name;
  return names;
}

// A film given by name or by coefficients -> explicit object; false (with an error) if unknown.
bool NormalizeFilm(json& film, const std::string& path, FieldErrors& errors) {
  if (film.is_string()) {
    const auto* preset = sail::FindFilm(film.get<std::string>());
    if (preset == nullptr) {
      errors.push_back({path, "unknown film preset '" + film.get<std::string>() +
                                  "': must be nea_scout_cp1 or an object {r, s, bf, bb, ef, eb}"});
      return false;
    }
    film = FilmToJson(*preset);
    return true;
  }
  bool complete = true;
  for (const char* key : {"r", "s", "bf", "bb", "ef", "eb"}) {
    if (!film.contains(key)) {
      errors.push_back({path + "/" + key, "is required"});
      complete = false;
    }
  }
  if (!film.contains("name")) film["name"] = "custom";
  if (!film.contains("source")) film["source"] = "given in the spec";
  return complete;
}

mission::MissionCheckSpec MissionSpecFromJson(const json& spec) {
  mission::MissionCheckSpec s;
  const json& craft = spec["spacecraft"];
  s.spacecraft = craft.value("name", craft.value("preset", std::string("custom")));
  s.nominal_sail_area_m2 = craft["sail_area_m2"];
  s.boom = BoomFromJson(craft["boom"]);
  s.spreader_length_m = craft["spreader_length_m"];
  const std::string model = spec["srp_model"];
  s.srp.kind = model == "ideal"              ? sail::SrpModelKind::kIdeal
               : model == "specular_diffuse" ? sail::SrpModelKind::kSpecularDiffuse
                                             : sail::SrpModelKind::kOptical;
  s.srp.eta = spec["eta"];
  s.srp.rho_specular = spec.value("rho_specular", 0.0);
  s.srp.rho_diffuse = spec.value("rho_diffuse", 0.0);
  s.srp.film = FilmFromJson(spec["film"]);
  s.srp.distance_au = spec["distance_au"];
  s.srp.include_transverse_force = spec["include_transverse_force"];
  s.control = spec["control"] == "stabilization" ? mission::Control::kStabilization
                                                 : mission::Control::kAttitude;
  const json& req = spec["requirements"];
  s.requirements.name = req.value("name", "custom");
  s.requirements.source = req.value("source", "");
  for (const auto& c : req["cases"])
    s.requirements.cases.push_back({c["sia_deg"], c["roll_torque_nm"], c["pitch_yaw_torque_nm"],
                                    c.value("from", s.requirements.name)});
  s.margin = spec["margin"];
  s.boom_model = ModelFromJson(spec["boom_model"]);
  s.elements = spec["elements"];
  s.max_tension_n = spec["max_tension_n"];
  s.max_twist_deg = spec["max_twist_deg"];
  const std::string roll = spec["roll_method"];
  s.roll_method = roll == "none"         ? mission::RollMethod::kNone
                  : roll == "simplified" ? mission::RollMethod::kSimplified
                  : roll == "tendon"     ? mission::RollMethod::kTendon
                                         : mission::RollMethod::kTrapezoid;
  s.roll_helical_turns = spec["roll_helical_turns"];
  s.curve_points = spec["curve_points"];
  s.tension_tolerance_n = spec["tension_tolerance_n"];
  s.twist_tolerance_deg = spec["twist_tolerance_deg"];
  s.root_finding =
      spec["root_finding"] == "brent" ? mission::RootFinding::kBrent : mission::RootFinding::kAuto;
  return s;
}

json CurveToJson(const mission::Curve& c) {
  json rows = json::array();
  for (const auto& r : c.rows) {
    json row = json::array();
    for (double v : r) row.push_back(Num(v));
    rows.push_back(row);
  }
  return {{"columns", c.columns}, {"rows", rows}};
}

// A boom length given beside the sail area must be the one Eq 2.3 gives, to rounding.
constexpr double kBoomLengthMatchM = 1e-9;

// Spacecraft: preset name or object (optionally on a preset) -> explicit object `craft`, `raw`
// the spec's own; false on an unknown preset.
bool ExpandSpacecraft(const json& spec, json& raw, json& craft,
                      const mission::SpacecraftPreset*& preset, FieldErrors& errors) {
  raw = spec["spacecraft"];
  if (raw.is_string()) raw = json{{"preset", raw}};
  craft = json::object();
  if (raw.contains("preset")) {
    preset = mission::FindSpacecraft(raw["preset"].get<std::string>());
    if (preset == nullptr) {
      errors.push_back({spec["spacecraft"].is_string() ? "/spacecraft" : "/spacecraft/preset",
                        "unknown spacecraft '" + raw["preset"].get<std::string>() +
                            "': must be one of " + PresetNames() + " or an object"});
      return false;
    }
    craft = {{"preset", preset->name},
             {"source", preset->source},
             {"sail_area_m2", preset->sail_area_m2},
             {"boom", {{"preset", preset->boom_preset}}},
             {"film", preset->film},
             {"spreader_length_m", preset->spreader_length_m}};
  }
  for (auto it = raw.begin(); it != raw.end(); ++it) {
    if (it.key() == "preset") continue;
    // A boom given on a spacecraft preset overrides fields of the preset's boom (so a sweep can
    // vary /spacecraft/boom/cable_radius_m of either craft), unless it names its own preset.
    if (it.key() == "boom" && craft.contains("boom") && it.value().is_object() &&
        !it.value().contains("preset")) {
      craft["boom"].update(it.value());
      continue;
    }
    craft[it.key()] = it.value();
  }
  if (!craft.contains("boom")) errors.push_back({"/spacecraft/boom", "is required (no preset)"});
  if (!craft.contains("spreader_length_m"))
    errors.push_back({"/spacecraft/spreader_length_m", "is required (no preset)"});
  if (!craft.contains("film")) craft["film"] = "nea_scout_cp1";
  return true;
}

// The boom's length by the boom_length rule (Eq 2.3 from the sail area, or given), the boom
// normalised, the area from the length (Eq 2.3 inverted) when only the length is given; false
// on errors.
bool ResolveBoomLength(const json& spec, const json& raw, json& craft, FieldErrors& errors) {
  const std::string rule = spec["boom_length"];
  const bool boom_length_given_in_spec = raw.contains("boom") && raw["boom"].contains("length_m");
  if (rule == "given") {
    if (!craft.contains("boom") ||
        (!craft["boom"].contains("length_m") && !craft["boom"].contains("preset")))
      errors.push_back({"/spacecraft/boom/length_m", "is required when boom_length is 'given'"});
  } else {
    if (!craft.contains("sail_area_m2"))
      errors.push_back(
          {"/spacecraft/sail_area_m2", "is required when boom_length is '" + rule + "' (Eq 2.3)"});
    if (boom_length_given_in_spec && craft.contains("sail_area_m2") &&
        craft["sail_area_m2"].is_number() && craft["sail_area_m2"].get<double>() > 0 &&
        std::abs(raw["boom"]["length_m"].get<double>() -
                 mission::BoomLengthFromArea(craft["sail_area_m2"], rule == "rounded")) >
            kBoomLengthMatchM)
      errors.push_back({"/spacecraft/boom/length_m",
                        "differs from the length Eq 2.3 gives for sail_area_m2 with boom_length "
                        "'" +
                            rule + "': drop it or set boom_length to 'given'"});
  }
  if (!errors.empty()) return false;
  // A boom without length_m takes it from the area (Eq 2.3) before it is normalised, so that
  // "sail_area_m2 without length_m" is complete, as the length_m check above asks.
  if (rule != "given" && craft["boom"].is_object() && !craft["boom"].contains("length_m") &&
      craft["sail_area_m2"].is_number() && craft["sail_area_m2"].get<double>() > 0)
    craft["boom"]["length_m"] =
        mission::BoomLengthFromArea(craft["sail_area_m2"], rule == "rounded");
  FieldErrors boom_errors;
  NormalizeBoomJson(craft["boom"], "/spacecraft/boom", boom_errors);
  errors.insert(errors.end(), boom_errors.begin(), boom_errors.end());
  if (!errors.empty()) return false;
  if (rule != "given") {
    const double area = craft["sail_area_m2"];
    if (area > 0) craft["boom"]["length_m"] = mission::BoomLengthFromArea(area, rule == "rounded");
  } else if (!craft.contains("sail_area_m2")) {
    const double l = craft["boom"]["length_m"];
    craft["sail_area_m2"] = mission::SailAreaFromBoomLength(l);
  }
  return true;
}

// The film (the top-level one overrides the spacecraft's) and the specular/diffuse
// reflectances' defaults from it; `craft` becomes /spacecraft. False on errors.
bool NormalizeFilmAndReflectances(json& spec, json& craft, FieldErrors& errors) {
  // Film: the top-level film overrides the spacecraft's.
  if (spec.contains("film")) {
    if (!NormalizeFilm(spec["film"], "/film", errors)) return false;
    craft.erase("film");
  } else {
    if (!NormalizeFilm(craft["film"], "/spacecraft/film", errors)) return false;
    spec["film"] = craft["film"];
    craft.erase("film");
  }
  spec["spacecraft"] = craft;
  if (spec["srp_model"] == "specular_diffuse") {
    // Defaults from the film (engine/sail/srp.hpp, SpecularDiffuseFromFilm).
    const auto rho = sail::SpecularDiffuseFromFilm(spec["film"]["r"], spec["film"]["s"]);
    if (!spec.contains("rho_specular")) spec["rho_specular"] = rho.specular;
    if (!spec.contains("rho_diffuse")) spec["rho_diffuse"] = rho.diffuse;
  }
  return true;
}

// Requirements: a named set (for the preset spacecraft) or a table; false on errors.
bool ExpandRequirements(json& spec, const mission::SpacecraftPreset* preset, FieldErrors& errors) {
  json& req = spec["requirements"];
  if (req.is_string()) {
    const std::string name = req;
    if (preset == nullptr) {
      errors.push_back({"/requirements", "the named sets (" + name +
                                             ") are for solar_cruiser and solar_polar_imager; "
                                             "a custom spacecraft needs {cases: [...]}"});
      return false;
    }
    const auto set = mission::NamedRequirements(name, preset->name);
    if (!set) {
      errors.push_back({"/requirements", "unknown requirement set '" + name +
                                             "': must be combined, envelope, sbir_2022, "
                                             "ecf_2022 or an object {cases: [...]}"});
      return false;
    }
    json cases = json::array();
    for (const auto& c : set->cases)
      cases.push_back({{"sia_deg", c.sia_deg},
                       {"roll_torque_nm", c.roll_torque_nm},
                       {"pitch_yaw_torque_nm", c.pitch_yaw_torque_nm},
                       {"from", c.from}});
    req = {{"name", set->name}, {"source", set->source}, {"cases", cases}};
  } else {
    if (!req.contains("name")) req["name"] = "custom";
    if (!req.contains("source")) req["source"] = "given in the spec";
  }
  return true;
}

// How a case's root was found: on the curve's interpolant, by Brent on the model, or not at all.
json RootFindingName(bool reachable, bool interpolated) {
  if (interpolated) return "interpolated";
  return reachable ? json("brent") : json(nullptr);
}

class MissionCheckKind final : public JobKind {
 public:
  MissionCheckKind()
      : JobKind("mission_check",
                "Cable tension, stroke, boom deflection and twist for margin x NASA's attitude "
                "torque (thesis ch. 2)",
                120) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    json raw, craft;
    const mission::SpacecraftPreset* preset = nullptr;
    if (!ExpandSpacecraft(spec, raw, craft, preset, errors)) return;
    if (!ResolveBoomLength(spec, raw, craft, errors)) return;
    if (!NormalizeFilmAndReflectances(spec, craft, errors)) return;
    if (!ExpandRequirements(spec, preset, errors)) return;
    engine::AppendErrors(errors, "", MissionSpecFromJson(spec).Validate());
  }

  // What the curves depend on: everything but the margin and the requirement torques (a case's
  // SIA and clock angle key its own curve inside the memo entry).
  static std::string CurveKey(const json& spec) {
    json key = spec;
    key.erase("margin");
    key.erase("requirements");
    return SpecHash("mission_check/curves", key);
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const auto s = MissionSpecFromJson(spec);
    const auto r = mission::RunMissionCheck(s, context.progress, context.mission_memo,
                                            context.mission_memo ? CurveKey(spec) : "");
    json py = json::array();
    for (const auto& c : r.pitch_yaw) {
      py.push_back({{"case", c.name},
                    {"sia_deg", c.sia_deg},
                    {"clock_deg", c.clock_deg},
                    {"booms_bent", c.booms_bent},
                    {"requirement_nm", c.requirement_nm},
                    {"required_torque_nm", c.required_torque_nm},
                    {"reachable", c.reachable},
                    {"required_tension_n", OptionalNum(c.required_tension_n)},
                    {"cable_displacement_m", OptionalNum(c.cable_displacement_m)},
                    {"boom_displacement_m", OptionalNum(c.boom_displacement_m)},
                    {"normal_force_n", OptionalNum(c.normal_force_n)},
                    {"undeformed_normal_force_n", Num(c.undeformed_normal_force_n)},
                    {"normal_force_loss_pct", OptionalNum(c.normal_force_loss_pct)},
                    {"max_torque_found_nm", Num(c.max_torque_found_nm)},
                    {"tension_at_max_torque_n", Num(c.tension_at_max_torque_n)},
                    {"largest_solvable_tension_n", OptionalNum(c.largest_solvable_actuation)},
                    {"requirement_from", c.requirement_source},
                    {"margin_at_limit", MarginAtLimit(c.max_torque_found_nm, c.requirement_nm)},
                    {"root_finding", RootFindingName(c.reachable, c.interpolated)},
                    {"verdict", VerdictToJson(c.verdict)},
                    {"curve", CurveToJson(c.curve)}});
    }
    json roll = json::array();
    for (const auto& c : r.roll) {
      json item = {{"case", c.name},
                   {"sia_deg", c.sia_deg},
                   {"clock_deg", c.clock_deg},
                   {"method", std::string(mission::RollMethodName(c.method))},
                   {"requirement_nm", c.requirement_nm},
                   {"required_torque_nm", c.required_torque_nm},
                   {"reachable", c.reachable},
                   {"required_twist_deg", OptionalNum(c.required_twist_deg)},
                   {"normal_force_n", OptionalNum(c.normal_force_n)},
                   {"undeformed_normal_force_n", Num(c.undeformed_normal_force_n)},
                   {"normal_force_loss_pct", OptionalNum(c.normal_force_loss_pct)},
                   {"max_torque_found_nm", Num(c.max_torque_found_nm)},
                   {"actuation_at_max_torque", Num(c.actuation_at_max_torque)},
                   {"largest_solvable_actuation", OptionalNum(c.largest_solvable_actuation)},
                   {"requirement_from", c.requirement_source},
                   {"margin_at_limit", MarginAtLimit(c.max_torque_found_nm, c.requirement_nm)},
                   {"root_finding", RootFindingName(c.reachable, c.interpolated)},
                   {"verdict", VerdictToJson(c.verdict)},
                   {"curve", CurveToJson(c.curve)}};
      if (c.method == mission::RollMethod::kTendon)
        item["required_tension_n"] = OptionalNum(c.required_tension_n);
      roll.push_back(item);
    }
    json binding = {{"pitch_yaw", nullptr}, {"roll", nullptr}};
    json out = {{"spacecraft", s.spacecraft},
                {"control", spec["control"]},
                {"requirements", spec["requirements"]},
                {"margin", s.margin},
                {"srp_model", spec["srp_model"]},
                {"include_transverse_force", s.srp.include_transverse_force},
                {"boom_model", spec["boom_model"]},
                {"elements", s.elements},
                {"boom_length_rule", spec["boom_length"]},
                {"boom_length_m", r.boom_length_m},
                {"sail_area_m2", s.nominal_sail_area_m2},
                {"sail_area_used_m2", r.sail_area_used_m2},
                {"pitch_yaw", py},
                {"roll", roll},
                {"required_tension_n", nullptr},
                {"cable_displacement_m", nullptr},
                {"boom_displacement_m", nullptr},
                {"required_twist_deg", nullptr},
                {"outcome", r.pass ? "pass" : "fail"},
                {"statics_solves", r.statics_solves},
                {"tolerances",
                 {{"tension_n", s.tension_tolerance_n}, {"twist_deg", s.twist_tolerance_deg}}},
                {"summary", r.summary}};
    if (r.binding_pitch_yaw >= 0) {
      const auto& b = r.pitch_yaw[r.binding_pitch_yaw];
      binding["pitch_yaw"] = b.name;
      out["required_tension_n"] = OptionalNum(b.required_tension_n);
      out["cable_displacement_m"] = OptionalNum(b.cable_displacement_m);
      out["boom_displacement_m"] = OptionalNum(b.boom_displacement_m);
    }
    if (r.binding_roll >= 0) {
      const auto& b = r.roll[r.binding_roll];
      binding["roll"] = b.name;
      out["required_twist_deg"] = OptionalNum(b.required_twist_deg);
      if (b.method == mission::RollMethod::kTendon)
        out["roll_required_tension_n"] = OptionalNum(b.required_tension_n);
    }
    out["binding"] = binding;
    return out;
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeMissionCheckKind() { return std::make_unique<MissionCheckKind>(); }

}  // namespace cablessail::jobs
