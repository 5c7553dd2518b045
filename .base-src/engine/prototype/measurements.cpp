#include "engine/prototype/measurements.hpp"

namespace cablessail::engine::prototype {

namespace {

constexpr double kMm = 1e-3;
constexpr double kWinchRadiusM = 0.25 * 0.0254;  // 0.25 in winch (§4.4)

std::vector<double> SetPoints() { return {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8}; }

std::vector<EquilibriumRow> Rows(const std::vector<std::vector<double>>& mm_rows) {
  std::vector<EquilibriumRow> out;
  for (const auto& r : mm_rows) out.push_back({r[0], r[1] * kMm, r[2]});
  return out;
}

PrototypeData Polycarbonate() {
  PrototypeData d;
  d.prototype = "polycarbonate_rod_3ft";
  d.winch_radius_m = kWinchRadiusM;
  d.set_points_rev = SetPoints();
  // Table 4.8: experimental equilibria (motor actuation rad, tip deflection mm, torque N·m).
  d.measured = Rows({{0.6282, 15.20, 0.0235},
                     {1.2564, 45.17, 0.0294},
                     {1.8847, 95.65, 0.1793},
                     {2.5130, 162.17, 0.2142},
                     {3.1410, 240.23, 0.2871},
                     {3.7694, 323.97, 0.3665},
                     {4.3977, 401.09, 0.4298},
                     {5.0260, 478.89, 0.6430}});
  // Table 4.6: the thesis' simulation (PRB model of ref. [20]) at the set points.
  d.thesis_simulated = Rows({{0.6283, 140.3526, 0.1579},
                             {1.2566, 270.2868, 0.3025},
                             {1.8850, 385.1375, 0.4356},
                             {2.5133, 481.6619, 0.5586},
                             {3.1416, 557.9021, 0.6729},
                             {3.7699, 613.0756, 0.7793},
                             {4.3982, 647.4245, 0.8788},
                             {5.0265, 662.0315, 0.9722}});
  // Table 4.9: the thesis' simulation rerun at the measured torques.
  d.thesis_at_measured_torque = Rows({{0.0899, 20.5162, 0.0235},
                                      {0.1127, 25.6934, 0.0294},
                                      {0.7179, 159.6427, 0.1793},
                                      {0.8666, 191.1275, 0.2142},
                                      {1.1871, 256.5697, 0.2871},
                                      {1.5524, 326.4640, 0.3665},
                                      {1.8565, 380.3217, 0.4298},
                                      {2.9729, 539.4855, 0.6430}});
  // Table 5.9.
  d.thesis_stretch = {{1.2566, 45.17 * kMm, 0.1991, 0.1584},
                      {2.5133, 162.17 * kMm, 0.7332, 0.2917},
                      {3.7699, 323.97 * kMm, 1.5345, 0.4070}};
  // Table 4.4.
  d.thesis_x1_vs_torque = {6.1969e-6, 0.8688, 0.1710, -0.2694, -0.0550, -0.1305, 0.0779};
  d.thesis_torque_vs_motor = {1.6679e-6,  0.2630,    -0.0195,   0.0016,
                              -1.1776e-4, 6.5142e-6, -1.7857e-7};
  d.thesis_sweep_max_tension_n = 200.0;
  d.provenance =
      "Thesis ch. 4, §4.4: 3 ft x 3/8 in polycarbonate rod CDCM, one cable on a 0.25 in winch "
      "driven by an ODrive D6374 in position control, set points 0.1-0.8 rev. Table 4.8: "
      "equilibria averaged over 12-14 s of each trial; tip deflection from Vicon markers (zeroed "
      "at the rest position, which sat 30.34 mm off straight; straight-line estimate from the two "
      "marker pairs nearest the tip, about 4 in short of it), motor position offset by the "
      "0.075 rev start-up reading, torque from the motor current with KT ~ 0.053 N·m/A (ch. 4; "
      "ch. 5 uses 0.0551). Tables 4.4 and 4.6: the thesis' PRB simulation (code of ref. [20]) on "
      "801 Chebyshev nodes over (0, 200 N) with order-6 fits; Table 4.9: that simulation at the "
      "measured torques; Table 5.9 (§5.6): model motor position giving the measured deflection, "
      "and its ratio to the set point (cable stretch). Values transcribed from the thesis text.";
  return d;
}

PrototypeData TapeTrac2p5() {
  PrototypeData d;
  d.prototype = "tape_trac_2p5m";
  d.winch_radius_m = kWinchRadiusM;
  d.set_points_rev = SetPoints();
  // Table 4.7: the thesis' simulation; no experiment on this boom is reported.
  d.thesis_simulated = Rows({{0.6283, 333.1305, 1.4685},
                             {1.2566, 651.2663, 2.8943},
                             {1.8850, 944.0947, 4.2793},
                             {2.5133, 1202.7734, 5.6252},
                             {3.1416, 1420.3351, 6.9336},
                             {3.7699, 1591.8906, 8.2060},
                             {4.3982, 1714.6700, 9.4437},
                             {5.0265, 1787.9477, 10.6480}});
  // Table 4.5.
  d.thesis_x1_vs_torque = {-2.3580e-6, 0.2261,    0.0014,    -5.5827e-4,
                           -1.9810e-5, 1.1430e-6, -3.0023e-9};
  d.thesis_torque_vs_motor = {-5.6853e-7, 2.3723,    -0.0568,   0.0016,
                              -8.6102e-5, 5.6619e-6, -1.5305e-7};
  d.thesis_sweep_max_tension_n = 2500.0;
  d.provenance =
      "Thesis ch. 4, §4.4: 2.5 m tape-measure TRAC boom (two Stanley 1 in C1095 tapes), 0.25 in "
      "winch. Table 4.7 and Table 4.5 are the thesis' PRB simulation (801 Chebyshev nodes over "
      "(0, 2500 N), order-6 fits); the thesis reports no measured equilibria for this boom.";
  return d;
}

PrototypeData TapeTrac1() {
  PrototypeData d;
  d.prototype = "tape_trac_1m";
  d.winch_radius_m = kWinchRadiusM;
  d.set_points_rev = SetPoints();
  d.thesis_sweep_max_tension_n = 2500.0;
  d.provenance =
      "Thesis ch. 4, §4.2.3: 1 m tape-measure TRAC boom, 0.25 in winch. The thesis gives neither "
      "simulated nor measured equilibria for this length; only the model is run here. Sweep "
      "range as for the 2.5 m boom (0-2500 N).";
  return d;
}

}  // namespace

std::optional<PrototypeData> FindPrototypeData(std::string_view prototype) {
  if (prototype == "polycarbonate_rod_3ft") return Polycarbonate();
  if (prototype == "tape_trac_2p5m") return TapeTrac2p5();
  if (prototype == "tape_trac_1m") return TapeTrac1();
  return std::nullopt;
}

std::vector<std::string> PrototypeNames() {
  return {"polycarbonate_rod_3ft", "tape_trac_1m", "tape_trac_2p5m"};
}

}  // namespace cablessail::engine::prototype
