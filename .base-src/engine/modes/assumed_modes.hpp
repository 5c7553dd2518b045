// Assumed-modes model of a tendon-driven boom as a uniform Euler-Bernoulli cantilever (thesis
// §3.3, Eq 3.5-3.16).
//
// Transverse deflection u(x, t) = Σ_i Ψ_i(x) q_i(t) (Eq 3.5), x ∈ [0, L] from the clamped root,
// u along +x1 (the direction a 0 deg tendon bends the boom). Shape functions: the clamped-free
// eigenfunctions
//   φ_i(x) = cosh β_i x − cos β_i x − σ_i (sinh β_i x − sin β_i x),
//   σ_i = (cosh β_i L + cos β_i L) / (sinh β_i L + sin β_i L),   1 + cos β_i L cosh β_i L = 0,
// scaled to Ψ_i(L) = 1, so q_i is mode i's share of the tip deflection in metres. They are
// evaluated in a cancellation-free form (cosh z − σ sinh z = ((1−σ)e^z + (1+σ)e^−z)/2).
// Energies T = ½∫ρA u̇² dx, V = ½∫EI u''² dx and Lagrange's equation (Eq 3.6-3.8) give
//   M q̈ + D q̇ + K q = f,   M_ij = ρA ∫Ψ_iΨ_j dx,   K_ij = EI ∫Ψ_i''Ψ_j'' dx   (Eq 3.9),
// integrated by composite Gauss-Legendre quadrature (so M, K come from the energies, not from
// the known orthogonality). Damping: D = d·I in these tip-normalised coordinates (thesis: d =
// 7e3, "arbitrary"), or modal damping ratios ζ_i.
// Tendon load (generalised force f_i = ∂(virtual work)/∂q_i):
//   kTipMoment: a tendon terminated at the tip disk at offset r from the neutral axis loads the
//     beam with a tip moment T·r (its compression of the beam is internal and, in linear theory,
//     does not bend it): f_i = T r Ψ_i'(L). This matches the statics models for small deflection.
//   kTipForce: the tension taken as a transverse tip force: f_i = T Ψ_i(L) (a reading of the
//     thesis' "reaction force on the beam due to the cable tension"; not physical for a tendon).
// The transient from rest under a step load is integrated exactly: the (classically damped)
// system is decoupled by the M-orthonormal modes of K v = ω² M v and each modal oscillator is
// propagated by its closed-form 2x2 transition matrix (under-, critically or over-damped), so
// the samples carry no integration error whatever the step.
// Decay envelope (Eq 3.10-3.12): y(t) = u_eq ± b e^(−c t); log(b) − c t is the least-squares
// line through y_L = log(±(y − u_eq)) (points with ±(y − u_eq) > 0) constrained to lie on or above
// every point. The thesis' Eq 3.15 prints '+' for the lower envelope; it is u_eq − b e^(−c t).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine::modes {

struct BeamSpec {
  double length_m = 0.0;
  double bending_stiffness_nm2 = 0.0;  // E·I about the bending axis
  double mass_per_length_kg_m = 0.0;   // ρ·A
  FieldErrors Validate() const;        // "/length_m", ...
};

enum class TendonLoad { kTipMoment, kTipForce };
enum class DampingModel { kScaledIdentity, kModalRatios };

struct DampingSpec {
  DampingModel model = DampingModel::kScaledIdentity;
  double coefficient = 7e3;    // kScaledIdentity: D = coefficient · I (N·s/m per tip-metre)
  std::vector<double> ratios;  // kModalRatios: one per mode, or one for all
};

// Roots β_i L of 1 + cos βL cosh βL = 0, i = 1..n (1.8751, 4.6941, 7.8548, ...).
std::vector<double> CantileverBetaL(int n);

// Mode shape Ψ_i (tip-normalised) and its first two x-derivatives at x.
struct ShapeValue {
  double psi = 0.0, dpsi = 0.0, ddpsi = 0.0;
};
ShapeValue CantileverShape(double beta_l, double length_m, double x_m);

struct ModalModel {
  int modes = 0;
  Eigen::MatrixXd mass, stiffness;  // Eq 3.9, from the energies
  Eigen::VectorXd beta_l;
  Eigen::VectorXd frequencies_rad_s;    // undamped ω_i, ascending
  Eigen::MatrixXd modes_m_orthonormal;  // V: Vᵀ M V = I, Vᵀ K V = diag(ω²)
  Eigen::VectorXd damping_ratios;       // ζ_i of the decoupled modes
  double non_classical_damping = 0.0;   // max |off-diagonal| / max |diagonal| of Vᵀ D V (dropped)
  Eigen::VectorXd tip_shape;            // Ψ_i(L) = 1
  Eigen::VectorXd tip_slope;            // Ψ_i'(L)
};

// `quadrature_points` Gauss-Legendre points per panel, 2 n + 2 panels over [0, L].
ModalModel BuildModalModel(const BeamSpec& beam, int modes, const DampingSpec& damping,
                           int quadrature_points = 16);

Eigen::VectorXd GeneralizedForce(const ModalModel& model, TendonLoad load, double tension_n,
                                 double cable_radius_m);

// Static tip deflection u_eq = Ψ(L)ᵀ K⁻¹ f (q̈ = q̇ = 0).
double StaticTipDeflection(const ModalModel& model, const Eigen::VectorXd& force);

// Eq 3.12: min ½‖a + s t − y_L‖² subject to a + s t_k ≥ y_L_k (t ascending). b = e^a, c = −s.
struct LogLineFit {
  bool valid = false;
  double log_b = 0.0, b = 0.0, c = 0.0;
  double rms_residual = 0.0;  // sqrt(mean((a + s t − y_L)²)) in log units
  int points = 0;
  std::string message;
};
LogLineFit FitUpperLogLine(const std::vector<double>& t, const std::vector<double>& y_log);

struct TransientSpec {
  double duration_s = 15.0;
  int output_samples = 1001;   // down-sampled series (exact values at these times)
  int points_per_period = 20;  // fine grid: of the fastest mode's period
  int max_steps = 2'000'000;   // cap on the fine grid (samples stay exact; peaks coarser)
  FieldErrors Validate() const;
};

struct Envelope {
  LogLineFit upper, lower;  // y ≤ u_eq + b e^(−ct) and y ≥ u_eq − b e^(−ct)
  bool valid = false;
  double b = 0.0, c = 0.0;  // the combined envelope: max b, min c (bounds both sides)
  std::string message;
};

struct TransientResult {
  double equilibrium_m = 0.0;
  std::vector<double> time_s, tip_m;  // output series
  int fine_steps = 0;
  double fine_step_s = 0.0;
  bool fine_grid_capped = false;
  Envelope envelope;
  int peaks = 0;  // local extrema of the fine series
  bool envelope_bounds_every_peak = false;
  double worst_peak_margin_m = 0.0;  // min over extrema of (bound − |y − u_eq|), ≥ 0 if bounded
  Verdict verdict;
};

// Tip response from rest to a step generalised force f applied at t = 0.
TransientResult SimulateStep(const ModalModel& model, const Eigen::VectorXd& force,
                             const TransientSpec& spec, const ProgressCallback& progress = {});

}  // namespace cablessail::engine::modes
