#include "jobs/kinds/boom_json.hpp"

#include <cmath>

namespace cablessail::jobs {

using engine::FieldErrors;
using nlohmann::json;
namespace boom = engine::boom;

namespace {

json SectionToJson(const boom::Section& s) {
  return {{"name", s.name}, {"i_xx_m4", s.i_xx_m4}, {"i_yy_m4", s.i_yy_m4},
          {"j_m4", s.j_m4}, {"area_m2", s.area_m2}, {"source", s.source}};
}

json MaterialToJson(const boom::Material& m) {
  return {{"name", m.name},
          {"youngs_modulus_pa", m.youngs_modulus_pa},
          {"shear_modulus_pa", m.shear_modulus_pa},
          {"density_kg_m3", m.density_kg_m3},
          {"poisson_ratio", m.poisson_ratio},
          {"source", m.source}};
}

const boom::Section* SectionPreset(const std::string& name) {
  static const auto& sections = *new const std::vector<boom::Section>{
      boom::NasaTracSection(), boom::TapeTracSection(), boom::CtmTubeSection()};
  for (const auto& s : sections) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::optional<boom::Material> MaterialPreset(const std::string& name) {
  for (const auto& m : boom::Materials()) {
    if (m.name == name) return m;
  }
  return std::nullopt;
}

// Section: preset or shape as the base, then explicit fields on top.
json NormalizeSection(const json& in, const json* base, const std::string& path,
                      FieldErrors& errors) {
  json out = base ? *base : json::object();
  if (in.contains("preset")) {
    out = SectionToJson(*SectionPreset(in["preset"].get<std::string>()));
  }
  if (in.contains("shape")) {
    const std::string shape = in["shape"];
    if (shape == "solid_rod") {
      if (!in.contains("diameter_m")) {
        errors.push_back({path + "/diameter_m", "is required for shape solid_rod"});
        return out;
      }
      out = SectionToJson(boom::SolidRodSection(in["diameter_m"].get<double>()));
    } else {
      if (!in.contains("outer_radius_m")) {
        errors.push_back({path + "/outer_radius_m", "is required for shape hollow_disk"});
        return out;
      }
      const double ro = in["outer_radius_m"], ri = in.value("inner_radius_m", 0.0);
      if (ri >= ro) {
        errors.push_back({path + "/inner_radius_m", "must be < outer_radius_m"});
        return out;
      }
      out = SectionToJson(boom::HollowDiskSection(ro, ri));
    }
  } else {
    for (const char* key : {"diameter_m", "outer_radius_m", "inner_radius_m"}) {
      if (in.contains(key)) errors.push_back({path + "/" + key, "needs a shape"});
    }
  }
  const bool explicit_values =
      in.contains("i_xx_m4") || in.contains("i_yy_m4") || in.contains("j_m4");
  for (const char* key : {"i_xx_m4", "i_yy_m4", "j_m4", "area_m2", "name", "source"}) {
    if (in.contains(key)) out[key] = in[key];
  }
  if (explicit_values && !in.contains("name")) out["name"] = "custom";
  if (explicit_values && !in.contains("source")) out["source"] = "given in the spec";
  if (!out.contains("area_m2")) out["area_m2"] = 0.0;
  for (const char* key : {"i_xx_m4", "i_yy_m4", "j_m4"}) {
    if (!out.contains(key))
      errors.push_back({path + "/" + key, "is required (no preset or shape gives it)"});
  }
  if (!out.contains("name")) out["name"] = "custom";
  if (!out.contains("source")) out["source"] = "given in the spec";
  return out;
}

json NormalizeMaterial(const json& in, const json* base, const std::string& path,
                       FieldErrors& errors) {
  json out = base ? *base : json::object();
  if (in.contains("preset")) out = MaterialToJson(*MaterialPreset(in["preset"].get<std::string>()));
  bool explicit_values = false;
  for (const char* key :
       {"youngs_modulus_pa", "shear_modulus_pa", "density_kg_m3", "poisson_ratio"}) {
    if (in.contains(key)) {
      out[key] = in[key];
      explicit_values = true;
    }
  }
  for (const char* key : {"name", "source"}) {
    if (in.contains(key)) out[key] = in[key];
  }
  if (explicit_values && !in.contains("source")) {
    out["source"] = out.value("source", std::string()) + (out.contains("source") ? "; " : "") +
                    "values overridden in the spec";
  }
  for (const char* key : {"youngs_modulus_pa", "shear_modulus_pa"}) {
    if (!out.contains(key))
      errors.push_back({path + "/" + key, "is required (no preset gives it)"});
  }
  if (!out.contains("density_kg_m3")) out["density_kg_m3"] = 0.0;
  if (!out.contains("poisson_ratio")) out["poisson_ratio"] = 0.0;
  if (!out.contains("name")) out["name"] = "custom";
  if (!out.contains("source")) out["source"] = "given in the spec";
  return out;
}

}  // namespace

json BoomToJson(const boom::BoomSpec& b) {
  return {{"length_m", b.length_m},
          {"disk_count", b.disk_count},
          {"cable_radius_m", b.cable_radius_m},
          {"section", SectionToJson(b.section)},
          {"material", MaterialToJson(b.material)}};
}

void NormalizeBoomJson(json& in, const std::string& path, FieldErrors& errors) {
  json out = json::object();
  if (in.contains("preset")) {
    const auto* preset = boom::FindBoomPreset(in["preset"].get<std::string>());
    out = BoomToJson(preset->spec);
    out["preset"] = preset->name;
  }
  for (const char* key : {"length_m", "disk_count", "cable_radius_m"}) {
    if (in.contains(key)) {
      out[key] = in[key];
    } else if (!out.contains(key)) {
      errors.push_back({path + "/" + key, "is required (no preset given)"});
    }
  }
  const json* base_section = out.contains("section") ? &out["section"] : nullptr;
  if (in.contains("section")) {
    out["section"] = NormalizeSection(in["section"], base_section, path + "/section", errors);
  } else if (!base_section) {
    errors.push_back({path + "/section", "is required (no preset given)"});
  }
  const json* base_material = out.contains("material") ? &out["material"] : nullptr;
  if (in.contains("material")) {
    out["material"] = NormalizeMaterial(in["material"], base_material, path + "/material", errors);
  } else if (!base_material) {
    errors.push_back({path + "/material", "is required (no preset given)"});
  }
  if (!errors.empty()) return;
  engine::AppendErrors(errors, path, BoomFromJson(out).Validate());
  in = std::move(out);
}

boom::BoomSpec BoomFromJson(const json& j) {
  boom::BoomSpec b;
  b.length_m = j["length_m"];
  b.disk_count = j["disk_count"];
  b.cable_radius_m = j["cable_radius_m"];
  const auto& s = j["section"];
  b.section = {s["name"], s["i_xx_m4"], s["i_yy_m4"], s["j_m4"], s["area_m2"], s["source"]};
  const auto& m = j["material"];
  b.material = {m["name"],          m["youngs_modulus_pa"], m["shear_modulus_pa"],
                m["density_kg_m3"], m["poisson_ratio"],     m["source"]};
  return b;
}

boom::TendonSpec TendonFromJson(const json& t) {
  boom::TendonSpec out;
  out.routing = t.value("routing", "direct") == "helical" ? boom::TendonRouting::kHelical
                                                          : boom::TendonRouting::kDirect;
  out.angle_deg = t.value("angle_deg", 0.0);
  out.helical_turns = t.value("helical_turns", 0.0);
  out.handedness =
      t.value("handedness", "right") == "left" ? boom::Handedness::kLeft : boom::Handedness::kRight;
  out.tension_n = t.value("tension_n", 0.0);
  return out;
}

boom::StaticsModel ModelFromJson(const json& name) {
  return boom::ParseModel(name.get<std::string>()).value_or(boom::StaticsModel::kCcsub);
}

void ValidateRange(const json& range, const std::string& path, FieldErrors& errors) {
  if (range["from"].get<double>() > range["to"].get<double>()) {
    errors.push_back({path + "/to", "must be >= from"});
  }
}

std::vector<double> RangePoints(const json& range) {
  engine::Spacing spacing = engine::Spacing::kUniform;
  engine::ParseSpacing(range.value("spacing", "uniform"), spacing);
  return engine::SamplePoints(spacing, range["from"], range["to"], range["points"],
                              range.value("seed", std::uint64_t{1}));
}

json Vec3ToJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d Vec3FromJson(const json& j) {
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

json VerdictToJson(const engine::Verdict& v) {
  return {{"converged", v.converged},
          {"iterations", v.iterations},
          {"residual", std::isfinite(v.residual) ? json(v.residual) : json(nullptr)},
          {"message", v.message}};
}

json BoomPresetCategories() {
  json booms = json::array(), sections = json::array(), materials = json::array();
  for (const auto& p : boom::BoomPresets()) {
    booms.push_back({{"name", p.name},
                     {"description", p.description},
                     {"source", p.source},
                     {"value", BoomToJson(p.spec)}});
  }
  for (const char* name : {"nasa_trac", "tape_trac", "ctm_tube"}) {
    const auto* s = SectionPreset(name);
    sections.push_back({{"name", s->name}, {"source", s->source}, {"value", SectionToJson(*s)}});
  }
  for (const auto& m : boom::Materials()) {
    materials.push_back({{"name", m.name}, {"source", m.source}, {"value", MaterialToJson(m)}});
  }
  return {{"boom", booms}, {"section", sections}, {"material", materials}};
}

}  // namespace cablessail::jobs
