// The prototype study behind the prototype_compare job (thesis §4.4, §5.6): the model runs of
// engine/prototype/prototype_compare.hpp set against the shipped measurements and the thesis'
// own simulated tables (engine/prototype/measurements.hpp). Errors are model − measured, in SI.
#pragma once

#include <optional>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/prototype/measurements.hpp"
#include "engine/prototype/prototype_compare.hpp"

namespace cablessail::engine::prototype {

struct SetPointError {
  double tip_deflection_m = 0.0, torque_nm = 0.0;                  // model − measured
  std::optional<double> tip_deflection_relative, torque_relative;  // over measured; none if 0
};

// One motor set point; thesis and measured rows only where they line up with the set points.
struct SetPointComparison {
  std::optional<EquilibriumRow> thesis_simulated, measured;
  std::optional<SetPointError> error;  // if measured and the model solved
};

// Mean errors over the set points with a measurement and a model solution.
struct Disagreement {
  int set_points_compared = 0;
  double mean_tip_error_m = 0.0, thesis_mean_tip_error_m = 0.0;
  double mean_torque_error_nm = 0.0, thesis_mean_torque_error_nm = 0.0;
};

struct TorquePointError {
  double tip_deflection_m = 0.0, motor_rad = 0.0;  // model − measured at the measured torque
};

struct TorquePointComparison {
  std::optional<EquilibriumRow> thesis;  // Table 4.9
  std::optional<TorquePointError> error;
};

struct MeasuredComparison {
  bool aligned = false;  // the spec's set points are the data set's own
  std::vector<SetPointComparison> set_points;
  std::optional<Disagreement> disagreement;
  std::vector<TorquePointComparison> at_measured_torques;
  std::vector<std::optional<double>> thesis_position_ratio;  // Table 5.9, per stretch point
  std::optional<double> ea_no_slack_n;                       // L_free / C0 if C0 > 0
};

struct PrototypeStudy {
  CompareResult model;
  MeasuredComparison comparison;  // filled only if model.verdict.converged
};

PrototypeStudy RunPrototypeStudy(const CompareSpec& spec, const PrototypeData& data,
                                 const ProgressCallback& progress = {});

}  // namespace cablessail::engine::prototype
