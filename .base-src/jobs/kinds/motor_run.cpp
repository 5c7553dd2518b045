// Kind motor_run (thesis ch. 5): JSON ↔ engine/motor. The engine does the physics; this adapter
// expands presets, derives SI gains from the ODrive units and designs, and makes one engine call,
// engine::motor::RunMotorWithLoad (with a boom load, the §5.6 statics sweep and load fit first).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/motor/boom_load.hpp"
#include "engine/motor/controller_design.hpp"
#include "engine/motor/motor_load.hpp"
#include "engine/motor/motor_sim.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace motor = engine::motor;

motor::MotorParams MotorFromJson(const json& m) {
  auto params = *motor::MotorPreset(m.value("preset", "odrive_d6374"));
  if (m.contains("kv_rpm_per_v")) {
    params.kv_rpm_per_v = m["kv_rpm_per_v"];
    params.torque_constant_nm_per_a = motor::TorqueConstantFromKv(params.kv_rpm_per_v);
  }
  params.torque_constant_nm_per_a =
      m.value("torque_constant_nm_per_a", params.torque_constant_nm_per_a);
  params.resistance_ohm = m.value("resistance_ohm", params.resistance_ohm);
  if (m.contains("inductance_h")) params.inductance_d_h = params.inductance_q_h = m["inductance_h"];
  params.pole_pairs = m.value("pole_pairs", params.pole_pairs);
  params.rotor_inertia_kg_m2 = m.value("rotor_inertia_kg_m2", params.rotor_inertia_kg_m2);
  params.max_current_a = m.value("max_current_a", params.max_current_a);
  params.max_voltage_v = m.value("max_voltage_v", params.max_voltage_v);
  if (m.contains("friction")) {
    const auto& f = m["friction"];
    params.friction.viscous_nm_s = f.value("viscous_nm_s", params.friction.viscous_nm_s);
    params.friction.coulomb_nm = f.value("coulomb_nm", params.friction.coulomb_nm);
    params.friction.static_max_nm = f.value("static_max_nm", params.friction.static_max_nm);
  }
  return params;
}

motor::WinchParams WinchFromJson(const json& w) {
  auto winch = motor::ThesisWinch();
  winch.radius_m = w.value("radius_m", winch.radius_m);
  winch.mass_kg = w.value("mass_kg", winch.mass_kg);
  winch.outer_radius_m = w.value("outer_radius_m", winch.outer_radius_m);
  winch.bore_radius_m = w.value("bore_radius_m", winch.bore_radius_m);
  if (w.contains("inertia_kg_m2")) winch.inertia_kg_m2 = w["inertia_kg_m2"].get<double>();
  return winch;
}

// Gains from the controller spec; a design that does not exist is an error on its field.
motor::ControllerParams ControllerFromJson(const json& c, const motor::MotorParams& m,
                                           FieldErrors& errors) {
  auto params = motor::ThesisController(m);
  const auto& cur = c["current"];
  const std::string design = cur["design"];
  const double bw = cur["bandwidth_rad_s"];
  if (design == "critically_damped_3db") {
    const auto d = motor::CurrentPiCriticallyDamped3dB(m.resistance_ohm, m.inductance_q_h, bw);
    if (!d.verdict.converged)
      errors.push_back({"/controller/current/bandwidth_rad_s", d.verdict.message});
    params.current_d = params.current_q = d.gains;
    params.current_design = "critically damped (zeta = 1), -3 dB at " + std::to_string(bw) +
                            " rad/s (thesis Eq 5.34-5.37)";
  } else if (design == "odrive_firmware") {
    params.current_d = params.current_q =
        motor::CurrentPiOdriveRule(m.resistance_ohm, m.inductance_q_h, bw);
    params.current_design =
        "ODrive firmware rule Kp = L*bw, Ki = R*bw at " + std::to_string(bw) + " rad/s";
  } else {
    for (const char* key : {"kp_v_per_a", "ki_v_per_a_s"}) {
      if (!cur.contains(key))
        errors.push_back(
            {std::string("/controller/current/") + key, "is required when design is explicit"});
    }
    params.current_d =
        params.current_q = {cur.value("kp_v_per_a", 0.0), cur.value("ki_v_per_a_s", 0.0)};
    params.current_design = "explicit";
  }
  const auto& vel = c["velocity"];
  params.velocity_kp_a_per_rad_s =
      vel.contains("kp_a_per_rad_s")
          ? vel["kp_a_per_rad_s"].get<double>()
          : motor::VelocityGainFromOdrive(vel["vel_gain_nm_per_rev_s"], m.torque_constant_nm_per_a);
  params.velocity_ki_a_per_rad =
      vel.contains("ki_a_per_rad")
          ? vel["ki_a_per_rad"].get<double>()
          : motor::VelocityIntegratorGainFromOdrive(vel["vel_integrator_gain_nm_per_rev"],
                                                    m.torque_constant_nm_per_a);
  const auto& pos = c["position"];
  params.position_kp_per_s = pos.contains("kp_per_s")
                                 ? pos["kp_per_s"].get<double>()
                                 : motor::PositionGainFromOdrive(pos["pos_gain_rev_s_per_rev"]);
  const auto& filter = c["input_filter"];
  params.input_filter_enabled = filter["enabled"];
  params.input_filter = motor::InputFilterGains(filter["bandwidth_rad_s"],
                                                filter["definition"] == "minus_3db"
                                                    ? motor::FilterBandwidth::kMinus3dB
                                                    : motor::FilterBandwidth::kNaturalFrequency);
  params.current_limit_a = c.value("current_limit_a", m.max_current_a);
  if (c.contains("velocity_limit_rad_s"))
    params.velocity_limit_rad_s = c["velocity_limit_rad_s"].get<double>();
  if (c.contains("voltage_limit_v")) params.voltage_limit_v = c["voltage_limit_v"].get<double>();
  params.timing = c["timing"] == "odrive_discrete" ? motor::ControlTiming::kOdriveDiscrete
                                                   : motor::ControlTiming::kContinuous;
  return params;
}

double StretchRatio(const json& spec, FieldErrors& errors) {
  const auto& ratio = spec["cable_stretch_ratio"];
  if (ratio.is_number()) return ratio;
  if (spec["mode"] != "position" || !spec["setpoint"].contains("position_rad")) {
    errors.push_back(
        {"/cable_stretch_ratio", "table_5_9 needs position mode with setpoint.position_rad"});
    return 1.0;
  }
  const double target = spec["setpoint"]["position_rad"];
  for (const auto& entry : motor::kThesisStretchRatios) {
    if (std::fabs(entry.setpoint_rad - target) < 1e-3) return entry.ratio;
  }
  errors.push_back({"/cable_stretch_ratio",
                    "table_5_9 has ratios only for set points 1.2566, 2.5133 and 3.7699 rad"});
  return 1.0;
}

struct BuiltRun {
  motor::MotorRunSpec spec;
  std::optional<motor::BoomLoadSpec> boom_load;  // the load's statics sweep and fit (§5.6)
};

// Builds the engine spec; with a boom load, also the spec of its sweep and fit, which
// engine::motor::RunMotorWithLoad runs (at normalisation only the shape of the load is checked).
BuiltRun BuildRun(const json& spec, FieldErrors& errors) {
  BuiltRun built;
  auto& s = built.spec;
  s.motor = MotorFromJson(spec["motor"]);
  s.winch = WinchFromJson(spec["winch"]);
  s.controller = ControllerFromJson(spec["controller"], s.motor, errors);
  s.mode = *motor::ParseMotorMode(spec["mode"].get<std::string>());
  const auto& sp = spec["setpoint"];
  s.setpoint.position_rad = sp.value("position_rad", 0.0);
  s.setpoint.current_a = sp.value("current_a", 0.0);
  s.setpoint.voltage_q_v = sp.value("voltage_v", 0.0);
  s.setpoint.voltage_d_v = sp.value("voltage_d_v", 0.0);
  s.ideal_motor = spec["ideal_motor"];
  const double eta = StretchRatio(spec, errors);
  const auto& load = spec["load"];
  if (load.contains("torque_poly_nm")) {
    s.load.torque_poly_nm = load["torque_poly_nm"].get<std::vector<double>>();
    s.load.tip_deflection_poly_m.clear();
    // The fitted range is known for Eq 5.42 (the default); a polynomial of the user's has none.
    if (s.load.torque_poly_nm != motor::ThesisTracBoomLoad().torque_poly_nm)
      s.load.fitted_range.reset();
  } else {
    built.boom_load = motor::BoomLoadSpec{BoomFromJson(load["boom"]),
                                          ModelFromJson(load["model"]),
                                          RangePoints(load["tension_n"]),
                                          s.winch.radius_m,
                                          load["order"],
                                          eta};
  }
  s.load.cable_stretch_ratio = eta;
  const auto& lim = spec["limits"];
  s.limits = {lim["safe_current_a"], lim["regen_continuous_w"], lim["regen_peak_w"],
              lim["supply_power_w"]};
  s.initial_position_rad = spec["initial_position_rad"];
  s.duration_s = spec["duration_s"];
  s.output_dt_s = spec["output_dt_s"];
  return built;
}

json LimitJson(const motor::LimitCheck& l) {
  return {{"name", l.name},
          {"unit", l.unit},
          {"limit", l.limit},
          {"peak", l.peak},
          {"peak_time_s", l.peak_time_s},
          {"exceeded", l.exceeded},
          {"first_exceeded_s", l.exceeded ? json(l.first_exceeded_s) : json(nullptr)},
          {"time_exceeded_s", l.time_exceeded_s},
          {"excess", l.exceeded ? json(l.excess) : json(nullptr)}};
}

// The output samples as a table (tip deflection when the load has its polynomial).
json SeriesJson(const motor::MotorRunResult& result, const motor::MotorLoad& load) {
  const bool with_tip = !load.tip_deflection_poly_m.empty();
  json columns = {"t_s",
                  "position_rad",
                  "velocity_rad_s",
                  "id_a",
                  "iq_a",
                  "vd_v",
                  "vq_v",
                  "torque_nm",
                  "load_torque_nm",
                  "friction_torque_nm",
                  "cable_tension_n",
                  "mech_power_w",
                  "loss_power_w",
                  "input_power_w"};
  if (with_tip) columns.push_back("tip_deflection_m");
  json rows = json::array();
  for (const auto& p : result.series) {
    json row = {p.t_s,
                p.position_rad,
                p.velocity_rad_s,
                p.id_a,
                p.iq_a,
                p.vd_v,
                p.vq_v,
                p.torque_nm,
                p.load_torque_nm,
                p.friction_torque_nm,
                p.cable_tension_n,
                p.mech_power_w,
                p.loss_power_w,
                p.input_power_w};
    if (with_tip) row.push_back(p.tip_deflection_m ? json(*p.tip_deflection_m) : json(nullptr));
    rows.push_back(std::move(row));
  }
  return {{"columns", columns}, {"rows", rows}};
}

// The result of a run: its series, final and peak values, energy balance, limits, stability,
// friction events, the gains used, the boom load's fit, integrator counts and verdict.
json ResultJson(const motor::MotorRunSpec& spec, const motor::MotorJobResult& job) {
  const auto& result = job.run;
  const auto& sum = result.summary;
  const auto& e = sum.energy;
  json limits = json::array();
  for (const auto& l : result.limits) limits.push_back(LimitJson(l));
  json load_fit = nullptr;
  if (job.load_fit) {
    const auto& t = job.load_fit->torque;
    load_fit = {{"torque_poly_nm", t.coefficients},
                {"rmse_nm", t.rmse},
                {"max_abs_error_nm", t.max_abs_error},
                {"r2", t.r_squared},
                {"tip_deflection_poly_m", job.load_fit->tip.coefficients},
                {"tip_rmse_m", job.load_fit->tip.rmse}};
  }
  const auto& c = spec.controller;
  return {{"series", SeriesJson(result, job.load)},
          {"final",
           {{"position_rad", sum.final_position_rad},
            {"position_error_rad", sum.final_position_error_rad},
            {"target_position_rad", sum.target_position_rad},
            {"velocity_rad_s", sum.final_velocity_rad_s},
            {"id_a", sum.final_id_a},
            {"iq_a", sum.final_iq_a},
            {"torque_nm", sum.final_torque_nm},
            {"load_torque_nm", sum.final_load_torque_nm},
            {"stuck", sum.stuck_at_end}}},
          {"peak",
           {{"velocity_rad_s", sum.peak_velocity_rad_s},
            {"current_a", sum.peak_current_a},
            {"iq_a", sum.peak_iq_a},
            {"mech_power_w", sum.peak_mech_power_w},
            {"loss_power_w", sum.peak_loss_power_w},
            {"input_power_w", sum.peak_input_power_w}}},
          {"energy_j",
           {{"input", e.input_j},
            {"mechanical", e.mechanical_j},
            {"loss", e.copper_loss_j},
            {"friction", e.friction_j},
            {"load_work", e.load_work_j},
            {"magnetic_change", e.magnetic_change_j},
            {"kinetic_change", e.kinetic_change_j},
            {"balance_relative", e.balance_relative}}},
          {"settling_time_s", sum.settling_time_s ? json(*sum.settling_time_s) : json(nullptr)},
          {"limits", limits},
          {"stability",
           {{"computed", sum.stability.computed},
            {"stable", sum.stability.stable},
            {"max_real_part_per_s", sum.stability.max_real_part_per_s},
            {"note", sum.stability.note}}},
          {"friction_events", {{"stick", sum.stick_events}, {"breakaway", sum.breakaway_events}}},
          {"controller_gains",
           {{"current_kp_v_per_a", c.current_q.kp},
            {"current_ki_v_per_a_s", c.current_q.ki},
            {"current_design", c.current_design},
            {"velocity_kp_a_per_rad_s", c.velocity_kp_a_per_rad_s},
            {"velocity_ki_a_per_rad", c.velocity_ki_a_per_rad},
            {"position_kp_per_s", c.position_kp_per_s},
            {"input_filter_kp_per_s", c.input_filter.kp},
            {"input_filter_ki_per_s2", c.input_filter.ki},
            {"torque_constant_nm_per_a", spec.motor.torque_constant_nm_per_a},
            {"total_inertia_kg_m2", sum.total_inertia_kg_m2},
            {"winch_inertia_from_geometry", spec.winch.InertiaFromGeometry()}}},
          {"load_fit", load_fit},
          {"cable_stretch_ratio", job.load.cable_stretch_ratio},
          {"dq_scaling",
           "amplitude-invariant Park (Eq 5.10-5.11): id, iq, vd, vq are phase peak values; "
           "copper loss (3/2) Rs (id^2 + iq^2), input power (3/2)(vd id + vq iq)"},
          {"integrator",
           {{"steps", sum.steps},
            {"rejected_steps", sum.rejected_steps},
            {"rhs_evaluations", sum.rhs_evaluations}}},
          {"warnings", result.warnings},
          {"verdict", VerdictToJson(result.verdict)},
          {"summary", result.summary_text}};
}

class MotorRunKind final : public JobKind {
 public:
  MotorRunKind()
      : JobKind("motor_run",
                "ODrive D6374 winding the cable under voltage, torque or position control (thesis "
                "ch. 5)",
                300) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    auto& load = spec["load"];
    if (!spec.contains("load") || load.is_null()) {
      load = {{"torque_poly_nm", motor::ThesisTracBoomLoad().torque_poly_nm}};
    }
    if (load.contains("torque_poly_nm") == load.contains("boom")) {
      errors.push_back({"/load", "give exactly one of torque_poly_nm or boom"});
      return;
    }
    if (load.contains("winch_radius_m")) {
      if (spec["winch"].contains("radius_m") &&
          spec["winch"]["radius_m"] != load["winch_radius_m"]) {
        errors.push_back({"/load/winch_radius_m", "differs from /winch/radius_m; give one"});
      }
      spec["winch"]["radius_m"] = load["winch_radius_m"];
      load.erase("winch_radius_m");
    }
    if (load.contains("boom")) {
      NormalizeBoomJson(load["boom"], "/load/boom", errors);
      if (!load.contains("model")) load["model"] = "ccsub";
      if (!load.contains("order")) load["order"] = 6;
      if (!load.contains("tension_n")) {
        load["tension_n"] = {
            {"from", 0.0}, {"to", 85.0}, {"points", 341}, {"spacing", "chebyshev"}, {"seed", 1}};
      }
      ValidateRange(load["tension_n"], "/load/tension_n", errors);
    } else {
      for (const char* key : {"model", "tension_n", "order"}) {
        if (load.contains(key))
          errors.push_back({std::string("/load/") + key, "applies only to a boom load"});
      }
    }
    const std::string mode = spec["mode"];
    const auto& sp = spec["setpoint"];
    const char* needed = mode == "position" ? "position_rad"
                         : mode == "torque" ? "current_a"
                                            : "voltage_v";
    if (!sp.contains(needed))
      errors.push_back({std::string("/setpoint/") + needed, "is required in " + mode + " mode"});
    if (spec["ideal_motor"].get<bool>() && mode != "voltage")
      errors.push_back({"/ideal_motor", "applies only to voltage mode"});
    if (!errors.empty()) return;
    auto built = BuildRun(spec, errors);
    if (!errors.empty()) return;
    if (spec["load"].contains("boom")) built.spec.load.torque_poly_nm = {0.0};  // checked in DoRun
    for (auto e : built.spec.Validate()) {
      if (e.path.rfind("/load/torque_poly_nm", 0) == 0 && spec["load"].contains("boom")) continue;
      errors.push_back(std::move(e));
    }
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    FieldErrors errors;
    const auto built = BuildRun(spec, errors);
    if (!errors.empty())
      throw JobFailure{"invalid_spec", errors[0].path + ": " + errors[0].message};
    const auto job =
        motor::RunMotorWithLoad(built.spec, built.boom_load, context.progress, &errors);
    if (!job.load_verdict.converged) throw JobFailure{"did_not_converge", job.load_verdict.message};
    if (!errors.empty())
      throw JobFailure{"invalid_spec", errors[0].path + ": " + errors[0].message};
    if (!job.run.verdict.converged) throw JobFailure{"did_not_converge", job.run.verdict.message};
    return ResultJson(built.spec, job);
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeMotorRunKind() { return std::make_unique<MotorRunKind>(); }

}  // namespace cablessail::jobs
