// Prototype comparison (thesis §4.4, §5.6): a tendon-driven prototype boom on a winch of radius
// r_w; motor angle p = Δl / r_w (Δl: the tendon's path shortening, no cable stretch), load torque
// τ = T·r_w (T: cable tension).
//  1. Sweep: T on Chebyshev nodes (Eq 3.2) over (0, T_max), solved with a statics model
//     (warm-started, ascending); order-k fits tip deflection vs τ and τ vs p (Tables 4.4/4.5).
//  2. At each motor set point p_k: the tension with Δl(T) = r_w p_k (root-found on the model, not
//     read off the fit) → tip deflection and torque (Tables 4.6/4.7), vs the measured (Table 4.8).
//  3. At each measured torque τ_i: T = τ_i / r_w → motor angle and tip deflection (Table 4.9).
//  4. Cable-stretch position ratio (Table 5.9): the motor angle at which the model (no stretch)
//     reaches the measured deflection (lowest tension that does), over the set point.
//  5. Elastic cable (beyond the thesis): the winch pays in r_w p; the boom takes Δl(T); the rest
//     is slack taken up plus elastic stretch: r_w p − Δl(T) = s0 + T·L_free / EA. With T from the
//     measured torque, (s0, C = L_free/EA) is a linear least-squares fit over the measurements;
//     the fitted law is then solved at each set point (Δl(T) + s0 + C T = r_w p) and compared
//     with the measured deflections and torques. Only C is identifiable; EA = L_free / C needs an
//     assumed free length L_free.
// Units SI; frames as engine/boom/statics.hpp (one direct tendon at 0 deg).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/prototype/measurements.hpp"

namespace cablessail::engine::prototype {

struct CompareSpec {
  boom::BoomSpec boom;
  boom::StaticsModel model = boom::StaticsModel::kCcsub;
  boom::StaticsOptions options;
  double winch_radius_m = 0.25 * 0.0254;
  std::vector<double> set_points_rev = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  double sweep_max_tension_n = 200.0;  // doubled (up to 4 times) until the sweep reaches the
                                       // largest set point
  int sweep_points = 801;
  int fit_order = 6;
  double cable_free_length_m = 1.0;  // assumed L_free for EA = L_free / C
  // Measurements (Table 4.8 layout); empty: simulation only.
  std::vector<EquilibriumRow> measured;
  FieldErrors Validate() const;  // paths relative to the spec
};

struct ModelPoint {
  bool solved = false;
  double tension_n = 0.0;
  double motor_rad = 0.0;  // Δl / r_w
  double tip_deflection_m = 0.0;
  double x1_m = 0.0;
  double torque_nm = 0.0;
  std::string message;  // why not solved
};

struct PolyRelation {
  std::vector<double> coefficients;  // ascending
  double r2 = 0.0;
};

struct ElasticCableFit {
  bool valid = false;
  double slack_m = 0.0;             // s0
  double compliance_m_per_n = 0.0;  // C = L_free / EA
  double ea_n = 0.0;                // L_free / C (0 when C <= 0)
  double stretch_rms_residual_m = 0.0;
  // Pure elastic law through the origin (no slack): s = C0 T.
  double compliance_no_slack_m_per_n = 0.0;
  double stretch_rms_residual_no_slack_m = 0.0;
  std::vector<double> stretch_m;      // per measurement: r_w p − Δl(T_measured)
  std::vector<ModelPoint> predicted;  // the fitted law solved at each measured motor angle
  double tip_rms_residual_m = 0.0;
  double torque_rms_residual_nm = 0.0;
  std::string message;
};

struct CompareResult {
  double sweep_max_tension_n = 0.0;
  // The sweep's rows: tension, motor angle Δl / r_w, tip deflection, load torque T r_w.
  std::vector<double> sweep_tension_n, sweep_motor_rad, sweep_tip_m, sweep_torque_nm;
  PolyRelation tip_vs_torque, torque_vs_motor;     // Tables 4.4 / 4.5
  std::vector<ModelPoint> at_set_points;           // Tables 4.6 / 4.7
  std::vector<double> fitted_tip_at_set_points_m;  // via the two fitted relations
  std::vector<ModelPoint> at_measured_torques;     // Table 4.9
  std::vector<ModelPoint> stretch_points;          // Table 5.9: model point at the measured tip
  std::vector<double> position_ratio;              // model motor / set point (nullopt -> NaN never
                                                   // leaves: see stretch_points[i].solved)
  ElasticCableFit elastic;
  int solves = 0;
  Verdict verdict;
};

CompareResult RunPrototypeCompare(const CompareSpec& spec, const ProgressCallback& progress = {});

}  // namespace cablessail::engine::prototype
