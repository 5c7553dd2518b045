// Polynomial forward kinematics of a tendon-driven boom (thesis §3.2, Tables 3.1-3.7).
//
// One tendon's tension T (N) is sampled on fit nodes over [a, b] (uniform grid, thesis §3.2.1, or
// Chebyshev nodes of Eq 3.2, §3.2.2); each sample is solved with the statics engine (ascending
// tension, warm-started) giving the tip pose p = [x1, x2, x3 (m), qw, qx, qy, qz] and the tendon's
// path shortening Δl (m, positive when pulled: the thesis' "sign flipped" cable-length change).
// Every requested pose component y is fitted by least squares (engine/fit/polyfit) as
//   y ≈ Σ_j c_j T^j   and   y ≈ Σ_j c_j Δl^j,   orders k = 1..6,
// with R² on the fit data and RMSE on two seeded validation sets of tensions: uniform-random and
// Chebyshev-random (x = (a+b)/2 + (b-a)/2 cos(π u), the standard form of the garbled Eq 3.3),
// each solved with the same statics model (validation Δl comes from the solve, like the thesis).
// Frames and units: see engine/boom/statics.hpp.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/fit/sampling.hpp"

namespace cablessail::engine::fk {

enum class FitAbscissa { kTension, kCableDisplacement };
std::string_view AbscissaName(FitAbscissa x);  // "tension_n" | "cable_displacement_m"
// Pose component index 0..6 <-> "x1_m", "x2_m", "x3_m", "qw", "qx", "qy", "qz".
std::string_view PoseComponentName(int index);
std::optional<int> ParsePoseComponent(std::string_view name);

// How the chosen polynomial per component is picked among all fits of a job.
enum class SelectionRule {
  // The thesis' rule (§3.2.1): the lowest order whose R² rounds to 1.0000 (R² >= 0.99995); among
  // the fits of that order, the lowest worst-case validation RMSE.
  kThesisR2,
  // The fit with the lowest worst-case (max of uniform- and Chebyshev-random) validation RMSE.
  kValidationRmse,
};

struct FkPolySpec {
  boom::BoomSpec boom;
  boom::StaticsModel model = boom::StaticsModel::kCcsub;
  boom::TendonSpec tendon;  // routing of the sampled tendon (its tension is ignored)
  boom::StaticsOptions options;
  double tension_from_n = 0.0;
  double tension_to_n = 85.0;
  int points = 341;
  std::vector<Spacing> nodes = {Spacing::kUniform, Spacing::kChebyshev};
  std::vector<int> orders = {1, 2, 3, 4, 5, 6};
  std::vector<int> components = {0, 2, 3, 5};  // x1, x3, qw, qy
  int validation_points = 500;
  std::uint64_t seed = 1;
  SelectionRule selection = SelectionRule::kThesisR2;
  // Unit-quaternion check of the chosen qw, qy (and qx, qz if fitted; absent ones count as 0).
  double unit_norm_tolerance = 1e-3;
  int unit_norm_check_points = 1001;

  // Paths relative to the spec ("/points", "/orders/2", "/boom/length_m", ...).
  FieldErrors Validate() const;
};

struct FkFit {
  int component = 0;
  FitAbscissa x = FitAbscissa::kTension;
  Spacing nodes = Spacing::kUniform;
  int order = 0;
  std::vector<double> coefficients;  // ascending powers of x
  double r2 = 0.0;
  double rmse_uniform_random = 0.0;
  double rmse_chebyshev_random = 0.0;
  double condition_number = 0.0;
};

struct FkSample {
  double tension_n = 0.0;
  double cable_displacement_m = 0.0;
  Eigen::Matrix<double, 7, 1> pose;
};

struct FkChoice {
  int component = 0;
  size_t fit_index = 0;  // into FkPolyResult::fits
  std::string reason;
};

struct UnitNormCheck {
  bool checked = false;  // false when qw was not among the chosen fits
  bool within_tolerance = false;
  double max_abs_error = 0.0;  // max over the range of |qw² + qx² + qy² + qz² − 1|
  double at_x = 0.0;           // where the maximum is, in the chosen fits' abscissa
  FitAbscissa x = FitAbscissa::kCableDisplacement;
  Spacing nodes = Spacing::kChebyshev;
  std::string note;
};

struct FkPolyResult {
  std::vector<std::vector<FkSample>> node_samples;  // per spec.nodes, ascending tension
  std::vector<FkSample> uniform_random, chebyshev_random;
  std::vector<FkFit> fits;
  std::vector<FkChoice> chosen;  // one per component
  UnitNormCheck unit_norm;
  int solves = 0;
  Verdict verdict;  // converged = every statics solve converged
};

// Runs the sweep, the validation solves and the fits. An unconverged solve ends the run with
// verdict.converged = false (its message names the tension). Throws Cancelled when `progress`
// returns false.
FkPolyResult RunFkPoly(const FkPolySpec& spec, const ProgressCallback& progress = {});

// max |Σ q_k(x)² − 1| over `points` uniform x in [from, to], for the given polynomial coefficient
// sets (the quaternion components that were fitted). Used for the unit-norm check and to test
// the thesis' Tables 3.3 and 3.6.
double MaxUnitNormError(const std::vector<std::vector<double>>& quaternion_polys, double from,
                        double to, int points, double* at_x = nullptr);

}  // namespace cablessail::engine::fk
