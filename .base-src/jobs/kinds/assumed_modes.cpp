// Kind assumed_modes (thesis §3.3): the boom as a uniform cantilever of its length, E·Lyy and
// ρ·A, n clamped-free assumed modes, step tension response, equilibrium, decay envelope,
// compared with beam theory, the statics models and the thesis. JSON <->
// engine::modes::ModesStudySpec; the physics is engine/modes/study.hpp (RunModesStudy).
#include <cmath>
#include <sstream>

#include "engine/modes/study.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace modes = engine::modes;
namespace boom = engine::boom;

double MassPerLength(const json& spec, const boom::BoomSpec& b) {
  if (spec.contains("mass_per_length_kg_m")) return spec["mass_per_length_kg_m"];
  return b.material.density_kg_m3 * b.section.area_m2;
}

modes::BeamSpec BeamFromJson(const json& spec) {
  const auto b = BoomFromJson(spec["boom"]);
  return {b.length_m, b.material.youngs_modulus_pa * b.section.i_yy_m4, MassPerLength(spec, b)};
}

modes::DampingSpec DampingFromJson(const json& d) {
  modes::DampingSpec out;
  if (d["model"] == "modal_ratios") {
    out.model = modes::DampingModel::kModalRatios;
    out.ratios = d["ratios"].get<std::vector<double>>();
  } else {
    out.coefficient = d["coefficient_n_s_m"];
  }
  return out;
}

modes::TendonLoad TendonLoadFromJson(const json& spec) {
  return spec["tendon_load"] == "tip_force" ? modes::TendonLoad::kTipForce
                                            : modes::TendonLoad::kTipMoment;
}

modes::TransientSpec TransientFromJson(const json& spec) {
  modes::TransientSpec t;
  t.duration_s = spec["duration_s"];
  t.output_samples = spec["output_samples"];
  t.points_per_period = spec["points_per_period"];
  t.max_steps = spec["max_steps"];
  return t;
}

json LogFitJson(const modes::LogLineFit& f) {
  if (!f.valid) return {{"valid", false}, {"points", f.points}, {"message", f.message}};
  return {{"valid", true},       {"b", f.b},           {"c", f.c},
          {"log_b", f.log_b},    {"points", f.points}, {"rms_residual", f.rms_residual},
          {"message", f.message}};
}

json VectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

modes::ModesStudySpec StudyFromJson(const json& spec) {
  modes::ModesStudySpec s;
  s.boom = BoomFromJson(spec["boom"]);
  s.beam = BeamFromJson(spec);
  s.modes = spec["modes"];
  s.damping = DampingFromJson(spec["damping"]);
  s.load = TendonLoadFromJson(spec);
  s.tension_n = spec["tension_n"];
  s.transient = TransientFromJson(spec);
  for (const auto& name : spec["compare_models"]) s.compare_models.push_back(ModelFromJson(name));
  s.thesis_comparison = spec["boom"].value("preset", "") == "solar_cruiser";
  return s;
}

json StaticsJson(const json& name, const modes::StaticsComparison& c) {
  if (!c.converged) return {{"model", name}, {"converged", false}, {"message", c.message}};
  return {{"model", name},
          {"converged", true},
          {"tip_deflection_m", c.tip_deflection_m},
          {"x1_m", c.x1_m},
          {"assumed_modes_minus_statics_m", c.assumed_modes_minus_statics_m},
          {"modal_truncation_m", c.modal_truncation_m},
          {"beam_theory_minus_statics_m", c.beam_theory_minus_statics_m},
          {"relative_difference", c.relative_difference}};
}

json ThesisJson(const modes::ThesisComparison& t, const modes::ModesStudy& study,
                const modes::BeamSpec& beam) {
  const double eq = study.response.equilibrium_m, bt = study.beam_theory_m;
  std::ostringstream note;
  note << "The thesis reports 1.8450 m for 2 N on the Solar Cruiser boom and could not match "
          "its statics model. With the tendon as a tip moment T·r on EI = E·Lyy ("
       << beam.bending_stiffness_nm2 << " N·m²) the assumed modes give " << eq
       << " m at this tension (beam theory " << bt
       << " m; the rest is modal truncation), in line with the statics models (their "
          "difference from beam theory is the geometric nonlinearity, small at u/L = "
       << bt / beam.length_m << "). 1.8450 m would need EI = " << t.ei_needed_tip_moment_nm2
       << " N·m² under a tip moment, or EI = " << t.ei_needed_tip_force_nm2
       << " N·m² if the tension were applied as a transverse tip force. A 2 N transverse tip "
          "force on E·π(ro⁴ − ri⁴) with the TRAC hollow-disk radii 11.39486/5.04486 mm (4× the "
          "hollow-disk I) gives "
       << t.hypothesis_tip_force_hollow_disk_4x_m
       << " m with these modes: consistent with the thesis' number, so a plausible "
          "(unconfirmed) "
          "reading is that its code applied the tension as a tip force and used that area "
          "moment. Not used by this model.";
  return {{"thesis_equilibrium_m", t.thesis_equilibrium_m},
          {"this_equilibrium_m", eq},
          {"ratio_thesis_to_this", t.ratio_thesis_to_this},
          {"ei_needed_tip_moment_nm2", t.ei_needed_tip_moment_nm2},
          {"ei_needed_tip_force_nm2", t.ei_needed_tip_force_nm2},
          {"hypothesis_tip_force_hollow_disk_4x_m", t.hypothesis_tip_force_hollow_disk_4x_m},
          {"note", note.str()}};
}

class AssumedModesKind final : public JobKind {
 public:
  AssumedModesKind()
      : JobKind("assumed_modes",
                "Assumed-modes cantilever: tension-step transient, equilibrium and decay envelope "
                "(thesis §3.3)",
                120) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    NormalizeBoomJson(spec["boom"], "/boom", errors);
    if (!errors.empty()) return;
    const auto b = BoomFromJson(spec["boom"]);
    if (!spec.contains("mass_per_length_kg_m") && !(b.section.area_m2 > 0.0)) {
      errors.push_back({"/mass_per_length_kg_m",
                        "is required: the boom's section has no area (area_m2 = 0, e.g. the NASA "
                        "TRAC section, whose area the thesis does not give); give "
                        "mass_per_length_kg_m or boom.section.area_m2"});
    }
    if (b.material.density_kg_m3 <= 0.0 && !spec.contains("mass_per_length_kg_m"))
      errors.push_back({"/mass_per_length_kg_m", "is required: the material has no density"});
    const auto& d = spec["damping"];
    const int n = spec["modes"];
    if (d["model"] == "modal_ratios") {
      if (!d.contains("ratios")) {
        errors.push_back({"/damping/ratios", "is required for model modal_ratios"});
      } else if (d["ratios"].size() != 1 && static_cast<int>(d["ratios"].size()) != n) {
        errors.push_back({"/damping/ratios", "must have 1 or `modes` (" + std::to_string(n) +
                                                 ") values, has " +
                                                 std::to_string(d["ratios"].size())});
      }
    } else if (d.contains("ratios")) {
      errors.push_back({"/damping/ratios", "only with model modal_ratios"});
    }
    engine::AppendErrors(errors, "", TransientFromJson(spec).Validate());
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const auto study = modes::RunModesStudy(StudyFromJson(spec), context.progress);
    const auto& model = study.model;
    const auto& r = study.response;
    const auto beam = BeamFromJson(spec);
    const int n = spec["modes"];
    const double tension = spec["tension_n"];
    const double beam_theory = study.beam_theory_m;
    json statics = json::array();
    for (size_t i = 0; i < study.statics.size(); ++i)
      statics.push_back(StaticsJson(spec["compare_models"][i], study.statics[i]));
    const json thesis = study.thesis ? ThesisJson(*study.thesis, study, beam) : json(nullptr);

    json rows = json::array();
    const auto& env = r.envelope;
    for (size_t j = 0; j < r.time_s.size(); ++j) {
      json row = {r.time_s[j], r.tip_m[j]};
      if (env.valid) {
        const double bound = env.b * std::exp(-env.c * r.time_s[j]);
        row.push_back(r.equilibrium_m + bound);
        row.push_back(r.equilibrium_m - bound);
      } else {
        row.push_back(nullptr);
        row.push_back(nullptr);
      }
      rows.push_back(std::move(row));
    }
    double residual = 0.0;
    if (env.upper.valid) residual = std::max(residual, env.upper.rms_residual);
    if (env.lower.valid) residual = std::max(residual, env.lower.rms_residual);

    std::ostringstream summary;
    summary << n << " modes, " << tension << " N step (" << spec["tendon_load"].get<std::string>()
            << "): equilibrium " << r.equilibrium_m << " m (beam theory " << beam_theory
            << " m); ω1 " << model.frequencies_rad_s[0] << " rad/s, ζ1 " << model.damping_ratios[0];
    if (env.valid) {
      summary << "; envelope u_eq ± " << env.b << "·e^(−" << env.c << " t)";
    } else {
      summary << "; no envelope";
    }
    if (model.damping_ratios[0] > 1.0) summary << " (first mode overdamped)";

    json result = {
        {"equilibrium_m", r.equilibrium_m},
        {"beam_theory_m", beam_theory},
        {"modal_frequencies_rad_s", VectorJson(model.frequencies_rad_s)},
        {"beta_l", VectorJson(model.beta_l)},
        {"damping_ratios", VectorJson(model.damping_ratios)},
        {"non_classical_damping", model.non_classical_damping},
        {"beam",
         {{"length_m", beam.length_m},
          {"bending_stiffness_nm2", beam.bending_stiffness_nm2},
          {"mass_per_length_kg_m", beam.mass_per_length_kg_m},
          {"tendon_load", spec["tendon_load"]},
          {"generalized_force", VectorJson(study.force)}}},
        {"envelope",
         {{"valid", env.valid},
          {"b", env.valid ? json(env.b) : json(nullptr)},
          {"c", env.valid ? json(env.c) : json(nullptr)},
          {"upper", LogFitJson(env.upper)},
          {"lower", LogFitJson(env.lower)},
          {"fit_residual", env.valid ? json(residual) : json(nullptr)},
          {"bounds_every_peak", r.envelope_bounds_every_peak},
          {"worst_peak_margin_m", r.worst_peak_margin_m},
          {"message", env.message}}},
        {"series", {{"columns", {"time_s", "tip_m", "upper_m", "lower_m"}}, {"rows", rows}}},
        {"peaks", r.peaks},
        {"fine_grid",
         {{"steps", r.fine_steps}, {"step_s", r.fine_step_s}, {"capped", r.fine_grid_capped}}},
        {"statics_comparison", statics},
        {"thesis_comparison", thesis},
        {"verdict", VerdictToJson(r.verdict)},
        {"summary", summary.str()}};
    return result;
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeAssumedModesKind() { return std::make_unique<AssumedModesKind>(); }

}  // namespace cablessail::jobs
