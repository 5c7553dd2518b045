#include "jobs/kinds/presets.hpp"

#include "engine/motor/motor_params.hpp"
#include "engine/sail/mission.hpp"
#include "engine/sail/srp.hpp"
#include "jobs/kinds/boom_json.hpp"

namespace cablessail::jobs {

using nlohmann::json;
namespace sail = engine::sail;
namespace motor = engine::motor;
namespace mission = engine::mission;

namespace {

json MotorPresets() {
  json out = json::array();
  for (const char* name : {"odrive_d6374", "odrive_d6374_datasheet_rs"}) {
    const auto m = *motor::MotorPreset(name);
    json provenance = json::object();
    for (const auto& [field, source] : m.provenance) provenance[field] = source;
    out.push_back({{"name", name},
                   {"source", provenance},
                   {"value",
                    {{"kv_rpm_per_v", m.kv_rpm_per_v},
                     {"torque_constant_nm_per_a", m.torque_constant_nm_per_a},
                     {"resistance_ohm", m.resistance_ohm},
                     {"inductance_h", m.inductance_q_h},
                     {"pole_pairs", m.pole_pairs},
                     {"rotor_inertia_kg_m2", m.rotor_inertia_kg_m2},
                     {"max_current_a", m.max_current_a},
                     {"max_voltage_v", m.max_voltage_v},
                     {"friction",
                      {{"viscous_nm_s", m.friction.viscous_nm_s},
                       {"coulomb_nm", m.friction.coulomb_nm},
                       {"static_max_nm", m.friction.static_max_nm}}}}}});
  }
  return out;
}

json FilmPresets() {
  json out = json::array();
  for (const auto& f : sail::FilmPresets()) {
    out.push_back(
        {{"name", f.name},
         {"source", f.source},
         {"value",
          {{"r", f.r}, {"s", f.s}, {"bf", f.bf}, {"bb", f.bb}, {"ef", f.ef}, {"eb", f.eb}}}});
  }
  return out;
}

json SpacecraftAndRequirements(json& requirements) {
  json out = json::array();
  requirements = json::array();
  for (const auto& c : mission::SpacecraftPresets()) {
    out.push_back({{"name", c.name},
                   {"source", c.source},
                   {"value",
                    {{"sail_area_m2", c.sail_area_m2},
                     {"boom_preset", c.boom_preset},
                     {"film", c.film},
                     {"spreader_length_m", c.spreader_length_m}}}});
    for (const char* set : {"combined", "sbir_2022", "ecf_2022"}) {
      const auto r = mission::NamedRequirements(set, c.name);
      if (!r) continue;
      json cases = json::array();
      for (const auto& rc : r->cases) {
        cases.push_back({{"sia_deg", rc.sia_deg},
                         {"roll_torque_nm", rc.roll_torque_nm},
                         {"pitch_yaw_torque_nm", rc.pitch_yaw_torque_nm}});
      }
      requirements.push_back({{"name", set},
                              {"spacecraft", c.name},
                              {"source", r->source},
                              {"value", {{"cases", cases}}}});
    }
  }
  return out;
}

}  // namespace

json PresetsJson() {
  json categories = BoomPresetCategories();
  json requirements;
  categories["spacecraft"] = SpacecraftAndRequirements(requirements);
  categories["requirements"] = requirements;
  categories["film"] = FilmPresets();
  categories["motor"] = MotorPresets();
  return {{"categories", categories}};
}

}  // namespace cablessail::jobs
