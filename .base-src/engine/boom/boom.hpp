// A tendon-driven boom: backbone of length L (m) from the root (origin, undeformed along +x3) to
// the tip, `disk_count` equally spaced disks at s_i = i L / n, i = 1..n (the tip disk included; the
// root plate at s = 0 is not counted), tendons routed through holes at `cable_radius_m` from the
// backbone. Presets reproduce the thesis' booms, each with its source.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "engine/boom/material.hpp"
#include "engine/boom/section.hpp"
#include "engine/common/status.hpp"

namespace cablessail::engine::boom {

struct BoomSpec {
  double length_m = 0.0;
  int disk_count = 0;  // equally spaced, tip disk included
  double cable_radius_m = 0.0;
  Section section;
  Material material;

  // Paths relative to the boom ("/length_m": "must be > 0", "/section/i_yy_m4": ...).
  FieldErrors Validate() const;
};

struct BoomPreset {
  std::string name;
  std::string description;
  std::string source;
  BoomSpec spec;
};

// All presets: solar_cruiser, solar_polar_imager, polycarbonate_rod_3ft, tape_trac_1m,
// tape_trac_2p5m (built once, immutable).
const std::vector<BoomPreset>& BoomPresets();
// The preset with this name, or nullptr.
const BoomPreset* FindBoomPreset(std::string_view name);

}  // namespace cablessail::engine::boom
