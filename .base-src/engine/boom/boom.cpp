#include "engine/boom/boom.hpp"

#include <cmath>

namespace cablessail::engine::boom {

FieldErrors BoomSpec::Validate() const {
  FieldErrors errors;
  if (!std::isfinite(length_m) || length_m <= 0.0) errors.push_back({"/length_m", "must be > 0"});
  if (disk_count < 1) errors.push_back({"/disk_count", "must be >= 1"});
  if (disk_count > 10000) errors.push_back({"/disk_count", "must be <= 10000"});
  if (!std::isfinite(cable_radius_m) || cable_radius_m <= 0.0)
    errors.push_back({"/cable_radius_m", "must be > 0"});
  AppendErrors(errors, "/section", section.Validate());
  AppendErrors(errors, "/material", material.Validate());
  return errors;
}

namespace {

constexpr double kInch = 0.0254;

std::vector<BoomPreset> MakePresets() {
  std::vector<BoomPreset> presets;
  presets.push_back(
      {"solar_cruiser",
       "Solar Cruiser TRAC boom (1650 m^2 sail)",
       "Thesis ch. 2: L = sqrt(A/2) for A = 1650 m^2 (28.72 m) rounded to 29 m (area used "
       "1682 m^2, +1.9 %); 20 disks; 2.0 cm cable radius; NASA TRAC section (Table 2.5, Lyy "
       "resists 0 deg bending); IM7/977-2 (Table 2.4).",
       {29.0, 20, 0.02, NasaTracSection(), Im7_977_2()}});
  presets.push_back(
      {"solar_polar_imager",
       "Solar Polar Imager TRAC boom (7000 m^2 sail)",
       "Thesis ch. 2: L = sqrt(A/2) for A = 7000 m^2 (59.16 m) rounded to 59 m (area used "
       "6962 m^2, -0.5 %); 20 disks; 2.0 cm cable radius; NASA TRAC section (Table 2.5); "
       "IM7/977-2 (Table 2.4).",
       {59.0, 20, 0.02, NasaTracSection(), Im7_977_2()}});
  presets.push_back(
      {"polycarbonate_rod_3ft",
       "Prototype 3 ft x 3/8 in polycarbonate rod",
       "Thesis ch. 4: Grainger 3 ft (0.9144 m) x 3/8 in polycarbonate rod, four "
       "beam elements including the end cap (Sec. 4.2.1-4.2.3), 0.5 in cable radius "
       "(Sec. 4.2.2); polycarbonate Table 4.2.",
       {36.0 * kInch, 4, 0.5 * kInch, SolidRodSection(0.375 * kInch), Polycarbonate()}});
  const char* tape_source =
      "Thesis ch. 4: tape-measure TRAC boom of two Stanley 1 in C1095 steel tapes (Table 4.3), "
      "Table 4.1 section (Lyy resists 0 deg bending), cable radius 14.80893 mm (centroid to outer "
      "web plus 3.175 mm hole, Sec. 4.2.3), three TRAC beam elements (Sec. 4.2.3: cables routed "
      "'through all three beam elements'; the thesis gives one count for both lengths).";
  presets.push_back({"tape_trac_1m",
                     "Prototype 1 m tape-measure TRAC boom",
                     tape_source,
                     {1.0, 3, 14.80893e-3, TapeTracSection(), C1095Steel()}});
  presets.push_back({"tape_trac_2p5m",
                     "Prototype 2.5 m tape-measure TRAC boom",
                     tape_source,
                     {2.5, 3, 14.80893e-3, TapeTracSection(), C1095Steel()}});
  return presets;
}

}  // namespace

const std::vector<BoomPreset>& BoomPresets() {
  static const auto& presets = *new const std::vector<BoomPreset>(MakePresets());
  return presets;
}

const BoomPreset* FindBoomPreset(std::string_view name) {
  for (const auto& preset : BoomPresets())
    if (preset.name == name) return &preset;
  return nullptr;
}

}  // namespace cablessail::engine::boom
