#include "engine/prototype/study.hpp"

#include <cmath>

namespace cablessail::engine::prototype {
namespace {

std::optional<double> Relative(double a, double b) {
  if (b != 0.0) return (a - b) / b;
  return std::nullopt;
}

void CompareSetPoints(const CompareSpec& s, const PrototypeData& data, const CompareResult& r,
                      MeasuredComparison& c) {
  c.aligned = s.set_points_rev == data.set_points_rev;
  double tip_err = 0, thesis_tip_err = 0, torque_err = 0, thesis_torque_err = 0;
  int compared = 0;
  for (size_t i = 0; i < s.set_points_rev.size(); ++i) {
    const auto& p = r.at_set_points[i];
    SetPointComparison row;
    if (c.aligned && i < data.thesis_simulated.size())
      row.thesis_simulated = data.thesis_simulated[i];
    if (c.aligned && i < s.measured.size()) {
      const auto& m = s.measured[i];
      row.measured = m;
      if (p.solved) {
        row.error = SetPointError{
            p.tip_deflection_m - m.tip_deflection_m, p.torque_nm - m.torque_nm,
            Relative(p.tip_deflection_m, m.tip_deflection_m), Relative(p.torque_nm, m.torque_nm)};
        tip_err += p.tip_deflection_m - m.tip_deflection_m;
        torque_err += p.torque_nm - m.torque_nm;
        if (i < data.thesis_simulated.size()) {
          thesis_tip_err += data.thesis_simulated[i].tip_deflection_m - m.tip_deflection_m;
          thesis_torque_err += data.thesis_simulated[i].torque_nm - m.torque_nm;
        }
        ++compared;
      }
    }
    c.set_points.push_back(std::move(row));
  }
  if (compared > 0)
    c.disagreement = Disagreement{compared, tip_err / compared, thesis_tip_err / compared,
                                  torque_err / compared, thesis_torque_err / compared};
}

void CompareAtMeasuredTorques(const CompareSpec& s, const PrototypeData& data,
                              const CompareResult& r, MeasuredComparison& c) {
  for (size_t i = 0; i < s.measured.size(); ++i) {
    const auto& m = s.measured[i];
    const auto& p = r.at_measured_torques[i];
    TorquePointComparison row;
    if (i < data.thesis_at_measured_torque.size()) row.thesis = data.thesis_at_measured_torque[i];
    if (p.solved)
      row.error =
          TorquePointError{p.tip_deflection_m - m.tip_deflection_m, p.motor_rad - m.motor_rad};
    c.at_measured_torques.push_back(row);
  }
  // The thesis' Table 5.9 row at the same motor angle (its angles are rounded to ~1e-3 rad).
  for (size_t i = 0; i < r.stretch_points.size(); ++i) {
    std::optional<double> ratio;
    for (const auto& t : data.thesis_stretch)
      if (std::abs(t.set_point_rad - s.measured[i].motor_rad) < 2e-3) ratio = t.position_ratio;
    c.thesis_position_ratio.push_back(ratio);
  }
}

}  // namespace

PrototypeStudy RunPrototypeStudy(const CompareSpec& spec, const PrototypeData& data,
                                 const ProgressCallback& progress) {
  PrototypeStudy study;
  study.model = RunPrototypeCompare(spec, progress);
  if (!study.model.verdict.converged) return study;
  CompareSetPoints(spec, data, study.model, study.comparison);
  CompareAtMeasuredTorques(spec, data, study.model, study.comparison);
  const double c0 = study.model.elastic.compliance_no_slack_m_per_n;
  if (c0 > 0) study.comparison.ea_no_slack_n = spec.cable_free_length_m / c0;
  return study;
}

}  // namespace cablessail::engine::prototype
