// The assumed-modes study behind the assumed_modes job (thesis §3.3): the step response of a
// boom's assumed-modes cantilever (engine/modes/assumed_modes.hpp), compared with linear beam
// theory and with the statics models at the same tension (one direct tendon at 0 deg), and for
// the Solar Cruiser boom with the thesis' 1.8450 m equilibrium at 2 N.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/modes/assumed_modes.hpp"

namespace cablessail::engine::modes {

struct ModesStudySpec {
  boom::BoomSpec boom;  // cable_radius_m is the tendon offset r; E and the section give the beam
  BeamSpec beam;        // the cantilever of the boom's length, E·Lyy, ρ·A
  int modes = 1;
  DampingSpec damping;
  TendonLoad load = TendonLoad::kTipMoment;
  double tension_n = 0.0;
  TransientSpec transient;
  std::vector<boom::StaticsModel> compare_models;
  bool thesis_comparison = false;  // the boom is the thesis' Solar Cruiser boom
};

// Assumed modes against one statics model; the differences are set only if converged.
struct StaticsComparison {
  boom::StaticsModel model = boom::StaticsModel::kCcsub;
  bool converged = false;
  std::string message;
  double tip_deflection_m = 0.0, x1_m = 0.0;
  double assumed_modes_minus_statics_m = 0.0;
  double modal_truncation_m = 0.0;  // assumed modes − beam theory
  double beam_theory_minus_statics_m = 0.0;
  double relative_difference = 0.0;  // (assumed modes − statics) / statics
};

// What the thesis' 1.8450 m (Solar Cruiser, 2 N) would need under each reading of the load.
struct ThesisComparison {
  double thesis_equilibrium_m = 0.0;
  double ratio_thesis_to_this = 0.0;
  double ei_needed_tip_moment_nm2 = 0.0;  // EI giving 1.8450 m under a tip moment T·r
  double ei_needed_tip_force_nm2 = 0.0;   // ... under a transverse tip force T
  // A tip force on E·π(ro⁴ − ri⁴) with the NASA TRAC hollow-disk radii (4× the hollow-disk I).
  double hypothesis_tip_force_hollow_disk_4x_m = 0.0;
};

struct ModesStudy {
  ModalModel model;
  Eigen::VectorXd force;  // generalised force of the tendon load
  TransientResult response;
  double beam_theory_m = 0.0;  // linear tip deflection: T r L²/(2EI) or T L³/(3EI)
  std::vector<StaticsComparison> statics;
  std::optional<ThesisComparison> thesis;
};

// progress covers the transient to 0.8 and the statics to 0.9; throws Cancelled.
ModesStudy RunModesStudy(const ModesStudySpec& spec, const ProgressCallback& progress);

}  // namespace cablessail::engine::modes
