#include "engine/modes/study.hpp"

#include <cmath>
#include <numbers>

namespace cablessail::engine::modes {
namespace {

constexpr double kThesisEquilibriumM = 1.8450;  // thesis §3.3, Solar Cruiser boom, 2 N
// NASA TRAC "hollow disk" radii (thesis Table 2.5 geometry; see schemas/common.json, nasa_trac).
constexpr double kTracOuterRadiusM = 11.39486e-3, kTracInnerRadiusM = 5.04486e-3;

StaticsComparison CompareWithStatics(const ModesStudySpec& spec, boom::StaticsModel model,
                                     double equilibrium_m, double beam_theory_m) {
  boom::StaticsLoad load;
  load.tendons.push_back(
      {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, spec.tension_n});
  const auto res = boom::SolveStatics(spec.boom, load, model);
  StaticsComparison c;
  c.model = model;
  c.converged = res.verdict.converged;
  c.message = res.verdict.message;
  if (!c.converged) return c;
  c.tip_deflection_m = res.tip_deflection_m;
  c.x1_m = res.tip.position_m.x();
  c.assumed_modes_minus_statics_m = equilibrium_m - res.tip_deflection_m;
  c.modal_truncation_m = equilibrium_m - beam_theory_m;
  c.beam_theory_minus_statics_m = beam_theory_m - res.tip_deflection_m;
  c.relative_difference = (equilibrium_m - res.tip_deflection_m) / res.tip_deflection_m;
  return c;
}

ThesisComparison CompareWithThesis(const ModesStudySpec& spec, double equilibrium_m) {
  const double L = spec.beam.length_m, T = spec.tension_n;
  ThesisComparison t;
  t.thesis_equilibrium_m = kThesisEquilibriumM;
  t.ratio_thesis_to_this = kThesisEquilibriumM / equilibrium_m;
  t.ei_needed_tip_moment_nm2 = T * spec.boom.cable_radius_m * L * L / (2.0 * kThesisEquilibriumM);
  t.ei_needed_tip_force_nm2 = T * L * L * L / (3.0 * kThesisEquilibriumM);
  const double i_hypothesis =
      std::numbers::pi * (std::pow(kTracOuterRadiusM, 4) - std::pow(kTracInnerRadiusM, 4));
  BeamSpec h = spec.beam;
  h.bending_stiffness_nm2 = spec.boom.material.youngs_modulus_pa * i_hypothesis;
  const auto hm = BuildModalModel(h, spec.modes, spec.damping);
  t.hypothesis_tip_force_hollow_disk_4x_m =
      StaticTipDeflection(hm, GeneralizedForce(hm, TendonLoad::kTipForce, T, 0.0));
  return t;
}

}  // namespace

ModesStudy RunModesStudy(const ModesStudySpec& spec, const ProgressCallback& progress) {
  ModesStudy s;
  s.model = BuildModalModel(spec.beam, spec.modes, spec.damping);
  s.force = GeneralizedForce(s.model, spec.load, spec.tension_n, spec.boom.cable_radius_m);
  s.response = SimulateStep(s.model, s.force, spec.transient,
                            [&](double f) { return !progress || progress(0.8 * f); });

  // Beam theory for the same load (the n-mode value converges to it).
  const double L = spec.beam.length_m, EI = spec.beam.bending_stiffness_nm2;
  s.beam_theory_m = spec.load == TendonLoad::kTipMoment
                        ? spec.tension_n * spec.boom.cable_radius_m * L * L / (2.0 * EI)
                        : spec.tension_n * L * L * L / (3.0 * EI);
  for (const auto model : spec.compare_models)
    s.statics.push_back(CompareWithStatics(spec, model, s.response.equilibrium_m, s.beam_theory_m));
  if (progress && !progress(0.9)) throw Cancelled{};
  if (spec.thesis_comparison) s.thesis = CompareWithThesis(spec, s.response.equilibrium_m);
  return s;
}

}  // namespace cablessail::engine::modes
