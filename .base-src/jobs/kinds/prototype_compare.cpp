// Kind prototype_compare (thesis §4.4, §5.6): the chapter-4 prototypes on a 0.25 in winch, the
// model at the motor set points against the measured equilibria (Table 4.8, shipped with its
// provenance in engine/prototype/measurements.cpp), the model at the measured torques (Table
// 4.9), the cable-stretch position ratios (Table 5.9) and a fitted elastic cable law. JSON <->
// engine::prototype::CompareSpec; model runs and model-vs-measured errors are
// engine/prototype/study.hpp (RunPrototypeStudy).
#include <cmath>
#include <numbers>
#include <sstream>
#include <type_traits>

#include "engine/prototype/study.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace proto = engine::prototype;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

proto::CompareSpec CompareSpecFromJson(const json& spec) {
  proto::CompareSpec s;
  const auto data = *proto::FindPrototypeData(spec["prototype"].get<std::string>());
  s.boom = BoomFromJson(spec["boom"]);
  s.model = ModelFromJson(spec["model"]);
  s.winch_radius_m = spec["winch_radius_m"];
  s.set_points_rev = spec["set_points_rev"].get<std::vector<double>>();
  s.sweep_points = spec["sweep_points"];
  s.sweep_max_tension_n = spec["sweep_max_tension_n"];
  s.fit_order = spec["fit_order"];
  s.cable_free_length_m = spec["cable_free_length_m"];
  if (spec["use_measurements"].get<bool>()) s.measured = data.measured;
  return s;
}

json Point(const proto::ModelPoint& p) {
  if (!p.solved) return {{"solved", false}, {"message", p.message}};
  return {{"solved", true},
          {"tension_n", p.tension_n},
          {"motor_rad", p.motor_rad},
          {"tip_deflection_m", p.tip_deflection_m},
          {"torque_nm", p.torque_nm}};
}

json Row(const proto::EquilibriumRow& r) {
  return {{"motor_rad", r.motor_rad},
          {"tip_deflection_m", r.tip_deflection_m},
          {"torque_nm", r.torque_nm}};
}

template <typename T>
json Opt(const std::optional<T>& v) {
  if (!v) return nullptr;
  if constexpr (std::is_same_v<T, proto::EquilibriumRow>) {
    return Row(*v);
  } else {
    return *v;
  }
}

json SetPointJson(double set_point_rev, const proto::CompareResult& r,
                  const proto::MeasuredComparison& c, size_t i) {
  const auto& cmp = c.set_points[i];
  json row = {{"set_point_rev", set_point_rev},
              {"motor_rad", set_point_rev * kTwoPi},
              {"simulated", Point(r.at_set_points[i])},
              {"fitted_tip_deflection_m", r.fitted_tip_at_set_points_m[i]},
              {"thesis_simulated", Opt(cmp.thesis_simulated)},
              {"measured", Opt(cmp.measured)},
              {"error", nullptr}};
  if (cmp.error) {
    row["error"] = {{"tip_deflection_m", cmp.error->tip_deflection_m},
                    {"tip_deflection_relative", Opt(cmp.error->tip_deflection_relative)},
                    {"torque_nm", cmp.error->torque_nm},
                    {"torque_relative", Opt(cmp.error->torque_relative)}};
  }
  return row;
}

json ElasticJson(const proto::CompareSpec& s, const proto::CompareResult& r,
                 const proto::MeasuredComparison& c) {
  const auto& e = r.elastic;
  json elastic = {{"valid", e.valid}, {"message", e.message}};
  if (!e.valid) return elastic;
  json rows = json::array();
  for (size_t i = 0; i < s.measured.size(); ++i) {
    rows.push_back({{"motor_rad", s.measured[i].motor_rad},
                    {"tension_n", r.at_measured_torques[i].tension_n},
                    {"stretch_m", e.stretch_m[i]},
                    {"predicted", Point(e.predicted[i])},
                    {"measured", Row(s.measured[i])}});
  }
  elastic.update({{"slack_m", e.slack_m},
                  {"compliance_m_per_n", e.compliance_m_per_n},
                  {"ea_n", e.ea_n},
                  {"cable_free_length_m", s.cable_free_length_m},
                  {"stretch_rms_residual_m", e.stretch_rms_residual_m},
                  {"no_slack",
                   {{"compliance_m_per_n", e.compliance_no_slack_m_per_n},
                    {"ea_n", Opt(c.ea_no_slack_n)},
                    {"stretch_rms_residual_m", e.stretch_rms_residual_no_slack_m}}},
                  {"tip_rms_residual_m", e.tip_rms_residual_m},
                  {"torque_rms_residual_nm", e.torque_rms_residual_nm},
                  {"rows", rows}});
  return elastic;
}

class PrototypeCompareKind final : public JobKind {
 public:
  PrototypeCompareKind()
      : JobKind("prototype_compare",
                "Prototype booms on a winch: model vs measured equilibria, cable stretch (thesis "
                "§4.4, §5.6)",
                120) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    const std::string name = spec["prototype"];
    const auto data = proto::FindPrototypeData(name);
    json boom = spec.contains("boom") ? spec["boom"] : json::object();
    if (boom.contains("preset") && boom["preset"] != name)
      errors.push_back({"/boom/preset", "must be the prototype's own preset (" + name + ")"});
    boom["preset"] = name;
    NormalizeBoomJson(boom, "/boom", errors);
    if (!errors.empty()) return;
    spec["boom"] = boom;
    if (!spec.contains("sweep_max_tension_n"))
      spec["sweep_max_tension_n"] = data->thesis_sweep_max_tension_n;
    if (!spec.contains("cable_free_length_m")) spec["cable_free_length_m"] = boom["length_m"];
    for (auto& e : CompareSpecFromJson(spec).Validate()) errors.push_back(std::move(e));
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const auto s = CompareSpecFromJson(spec);
    const auto data = *proto::FindPrototypeData(spec["prototype"].get<std::string>());
    const auto study = proto::RunPrototypeStudy(s, data, context.progress);
    const auto& r = study.model;
    const auto& c = study.comparison;
    if (!r.verdict.converged) throw JobFailure{"did_not_converge", r.verdict.message};

    json set_points = json::array();
    for (size_t i = 0; i < s.set_points_rev.size(); ++i)
      set_points.push_back(SetPointJson(s.set_points_rev[i], r, c, i));
    json disagreement = nullptr;
    if (c.disagreement) {
      const auto& d = *c.disagreement;
      disagreement = {{"set_points_compared", d.set_points_compared},
                      {"mean_tip_error_m", d.mean_tip_error_m},
                      {"thesis_mean_tip_error_m", d.thesis_mean_tip_error_m},
                      {"mean_torque_error_nm", d.mean_torque_error_nm},
                      {"thesis_mean_torque_error_nm", d.thesis_mean_torque_error_nm}};
    }
    json at_torque = json::array();
    for (size_t i = 0; i < s.measured.size(); ++i) {
      const auto& t = c.at_measured_torques[i];
      json row = {{"measured", Row(s.measured[i])},
                  {"simulated", Point(r.at_measured_torques[i])},
                  {"thesis", Opt(t.thesis)},
                  {"error", nullptr}};
      if (t.error)
        row["error"] = {{"tip_deflection_m", t.error->tip_deflection_m},
                        {"motor_rad", t.error->motor_rad}};
      at_torque.push_back(std::move(row));
    }
    json stretch = json::array();
    for (size_t i = 0; i < r.stretch_points.size(); ++i) {
      const auto& m = s.measured[i];
      const auto& p = r.stretch_points[i];
      stretch.push_back({{"motor_rad", m.motor_rad},
                         {"measured_tip_deflection_m", m.tip_deflection_m},
                         {"model_motor_rad", p.solved ? json(p.motor_rad) : json(nullptr)},
                         {"position_ratio", p.solved ? json(r.position_ratio[i]) : json(nullptr)},
                         {"thesis_position_ratio", Opt(c.thesis_position_ratio[i])},
                         {"message", p.message}});
    }
    const auto& e = r.elastic;
    const json elastic = ElasticJson(s, r, c);

    json sweep_rows = json::array();
    for (size_t k = 0; k < r.sweep_tension_n.size(); ++k)
      sweep_rows.push_back(
          {r.sweep_tension_n[k], r.sweep_motor_rad[k], r.sweep_tip_m[k], r.sweep_torque_nm[k]});
    auto relation = [](const proto::PolyRelation& rel, const std::vector<double>& thesis) {
      return json{{"coefficients", rel.coefficients},
                  {"r2", rel.r2},
                  {"thesis_coefficients", thesis.empty() ? json(nullptr) : json(thesis)}};
    };

    std::ostringstream summary;
    summary << spec["prototype"].get<std::string>() << " (" << spec["model"].get<std::string>()
            << "): " << s.set_points_rev.size() << " set points";
    if (c.disagreement) {
      summary << "; model tip deflection exceeds the measured by "
              << 1e3 * c.disagreement->mean_tip_error_m << " mm on average (thesis "
              << 1e3 * c.disagreement->thesis_mean_tip_error_m << " mm)";
    } else {
      summary << "; no measurements for this prototype";
    }
    if (e.valid)
      summary << "; elastic cable C = " << e.compliance_m_per_n << " m/N, slack " << e.slack_m
              << " m, tip RMS residual " << 1e3 * e.tip_rms_residual_m << " mm";
    return {{"set_points", set_points},
            {"disagreement", disagreement},
            {"at_measured_torques", at_torque},
            {"cable_stretch", stretch},
            {"elastic_cable", elastic},
            {"fitted_relations",
             {{"tip_deflection_vs_torque", relation(r.tip_vs_torque, data.thesis_x1_vs_torque)},
              {"torque_vs_motor", relation(r.torque_vs_motor, data.thesis_torque_vs_motor)},
              {"order", s.fit_order}}},
            {"sweep",
             {{"max_tension_n", r.sweep_max_tension_n},
              {"table",
               {{"columns", {"tension_n", "motor_rad", "tip_deflection_m", "torque_nm"}},
                {"rows", sweep_rows}}}}},
            {"data_set",
             {{"prototype", data.prototype},
              {"measured_rows", data.measured.size()},
              {"winch_radius_m", data.winch_radius_m},
              {"provenance", data.provenance},
              {"aligned_with_set_points", c.aligned}}},
            {"verdict", VerdictToJson(r.verdict)},
            {"summary", summary.str()}};
  }
};

}  // namespace

std::unique_ptr<JobKind> MakePrototypeCompareKind() {
  return std::make_unique<PrototypeCompareKind>();
}

}  // namespace cablessail::jobs
