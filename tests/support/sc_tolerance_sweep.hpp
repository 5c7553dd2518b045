// Issue 24's tolerance sweep, shared by the sampling tests and benchmarks: Solar Cruiser at
// attitude control, roll none, max_tension_n 200, the cable radius drawn from N(0.02, 0.002) m
// and, with `margin_axis`, the margin from U(1.8, 2.2). Each child's tension is then
// kScTensionTimesRadiusNm / r · margin / 2 exactly (solar_cruiser_closed_form.hpp).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace cablessail::testing {

inline nlohmann::json ScToleranceBase() {
  return {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", nlohmann::json::object()}}},
          {"control", "attitude"},
          {"roll_method", "none"},
          {"max_tension_n", 200}};
}

inline nlohmann::json ScToleranceSweep(const std::string& sampling, int samples,
                                       bool margin_axis = false) {
  nlohmann::json axes = {{{"path", "/spacecraft/boom/cable_radius_m"},
                          {"distribution", {{"type", "normal"}, {"mean", 0.02}, {"sd", 0.002}}}}};
  if (margin_axis) {
    axes.push_back(
        {{"path", "/margin"}, {"distribution", {{"type", "uniform"}, {"min", 1.8}, {"max", 2.2}}}});
  }
  return {{"kind", "mission_check"},
          {"base", ScToleranceBase()},
          {"mode", "sample"},
          {"sampling", sampling},
          {"samples", samples},
          {"seed", 7},
          {"axes", axes},
          {"collect", {{"tension_n", "/required_tension_n"}, {"outcome", "/outcome"}}}};
}

}  // namespace cablessail::testing
