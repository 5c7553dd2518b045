// Prototype data set of the thesis, chapter 4 (§4.4) and chapter 5 (§5.6), shipped as compiled
// C++ data with its provenance. Why C++ and not JSON: engine/ does no I/O (architecture rule),
// the data set is small and immutable, and compiled in it is versioned with the engine (the
// results' engine_version covers it), cannot go missing at run time, and the tests can load it
// without a file path. Units as the thesis prints them are converted to SI here (mm -> m).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cablessail::engine::prototype {

// One equilibrium row: motor actuation (rad), tip deflection (m), load torque at the winch (N·m).
struct EquilibriumRow {
  double motor_rad = 0.0;
  double tip_deflection_m = 0.0;
  double torque_nm = 0.0;
};

// Table 5.9: the model's motor position that gives the measured deflection, per set point.
struct StretchRow {
  double set_point_rad = 0.0;
  double measured_tip_deflection_m = 0.0;
  double model_motor_rad = 0.0;
  double position_ratio = 0.0;
};

struct PrototypeData {
  std::string prototype;  // boom preset name
  double winch_radius_m = 0.0;
  std::vector<double> set_points_rev;
  std::vector<EquilibriumRow> measured;                   // Table 4.8 (empty: not measured)
  std::vector<EquilibriumRow> thesis_simulated;           // Table 4.6 / 4.7 (PRB model of [20])
  std::vector<EquilibriumRow> thesis_at_measured_torque;  // Table 4.9
  std::vector<StretchRow> thesis_stretch;                 // Table 5.9
  // Tables 4.4 / 4.5: x1 (m) vs load torque (N·m) and load torque vs motor position (rad),
  // ascending coefficients c0..c6 (as printed, 4-5 significant digits).
  std::vector<double> thesis_x1_vs_torque, thesis_torque_vs_motor;
  double thesis_sweep_max_tension_n = 0.0;  // §4.4: 801 Chebyshev nodes on (0, this)
  std::string provenance;
};

// polycarbonate_rod_3ft, tape_trac_1m, tape_trac_2p5m; nullopt otherwise.
std::optional<PrototypeData> FindPrototypeData(std::string_view prototype);
std::vector<std::string> PrototypeNames();

}  // namespace cablessail::engine::prototype
