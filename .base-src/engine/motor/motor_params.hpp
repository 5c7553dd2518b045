// Motor, winch and friction parameters for the CDCM motor simulation (thesis §5.3, Tables 5.2–5.6).
//
// Torque constant from the speed constant (Eq 5.1), sinusoidal commutation:
//   KT = (3/2) · (1/√3) · (60/(2π)) / KV          [N·m/A_pk], KV in rpm per V_LL,pk
// dq scaling: amplitude-invariant Clarke/Park (Eq 5.10–5.11, the 2/3 factor), so id, iq, vd, vq are
// phase-neutral peak amplitudes and Te = (3/2)·p·(λpm·iq + (Ld − Lq)·id·iq) (Eq 5.19). With Ld =
// Lq, Te = KT·iq gives the permanent-magnet flux linkage λpm = KT / ((3/2)·p)  [Wb], and the q-axis
// back-EMF eq = ωe·λpm = p·ωm·λpm = (2/3)·KT·ωm  [V] (Eq 5.16, 5.22).
// Inductances Ld, Lq are phase-neutral (ODrive measures phase-neutral, §5.3), so Ld = Lq = L_phase.
// Rotation: positive motor position reels cable in (increases tension); rad, rad/s.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine::motor {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInchM = 0.0254;

// Eq 5.1: torque constant [N·m/A] from KV [rpm/V_LL,pk].
double TorqueConstantFromKv(double kv_rpm_per_v);

// Combined static/Coulomb/viscous friction (Eq 5.21), all on the motor shaft.
struct FrictionParams {
  double viscous_nm_s = 0.0;   // Bv [N·m·s/rad]
  double coulomb_nm = 0.0;     // Bc [N·m], kinetic friction magnitude while slipping
  double static_max_nm = 0.0;  // Bs,max [N·m], breakaway torque at rest; must be ≥ Bc
  FieldErrors Validate() const;
};

// Winch drum on the motor shaft. Its inertia is computed from its geometry (a uniform thick-walled
// cylinder, I = m·(r_o² + r_i²)/2) unless `inertia_kg_m2` is given explicitly.
struct WinchParams {
  double radius_m = 0.25 * kInchM;  // cable drum radius: tension = torque / radius (Eq 5.45)
  double mass_kg = 0.01291;         // Prusa Slicer filament mass (§5.3)
  // Geometry for the inertia; outer radius 0 means "the drum radius".
  double outer_radius_m = 0.0;
  double bore_radius_m = 0.0;
  std::optional<double> inertia_kg_m2;  // explicit override (e.g. the thesis' printed value)

  double OuterRadiusM() const { return outer_radius_m > 0.0 ? outer_radius_m : radius_m; }
  // Explicit inertia if set, else m·(r_o² + r_i²)/2.
  double InertiaKgM2() const;
  bool InertiaFromGeometry() const { return !inertia_kg_m2.has_value(); }
  FieldErrors Validate() const;
};

// PMSM parameters (Table 5.1 symbols).
struct MotorParams {
  std::string name;
  double kv_rpm_per_v = 0.0;              // speed constant, rpm per V_LL,pk
  double torque_constant_nm_per_a = 0.0;  // KT [N·m/A_pk]; Eq 5.1 from KV in the presets
  double resistance_ohm = 0.0;            // Rs, phase-neutral [Ω]
  double inductance_d_h = 0.0;            // Ld, phase-neutral [H]
  double inductance_q_h = 0.0;            // Lq, phase-neutral [H]
  int pole_pairs = 0;                     // p
  double rotor_inertia_kg_m2 = 0.0;       // rotor J [kg·m²] (winch added separately)
  double max_current_a = 0.0;             // datasheet peak phase current [A]
  double max_voltage_v = 0.0;             // datasheet max voltage [V_LL,pk]
  FrictionParams friction;
  // Field → where the value comes from (thesis table, datasheet, derived, measured).
  std::vector<std::pair<std::string, std::string>> provenance;

  // λpm = KT / ((3/2)·p) [Wb] (amplitude-invariant, Eq 5.19 with Ld = Lq).
  double FluxLinkageWb() const;
  // q-axis back-EMF per mechanical rad/s: p·λpm = (2/3)·KT [V·s/rad].
  double BackEmfConstantVSPerRad() const;
  // Largest dq voltage amplitude the inverter can apply: V_LL,pk / √3 (phase-neutral peak).
  double MaxPhaseVoltageV() const;
  FieldErrors Validate() const;
};

enum class ResistanceSource { kMeasured, kDatasheet };

// ODrive D6374 (Tables 5.2, 5.3, 5.4, 5.6): KV 150, KT from Eq 5.1, Rs 44 mΩ measured (39 mΩ
// datasheet), L 23.77 µH, 7 pole pairs (12N14P), rotor J 1e-4 kg·m², 70 A, 48 V.
MotorParams OdriveD6374(ResistanceSource resistance = ResistanceSource::kMeasured);

// The thesis' winch (§4.3, §5.3): 0.25 in radius, 12.91 g; inertia from geometry.
WinchParams ThesisWinch();

// The inertia printed in §5.3 (0.66164 "kg·m²"). It is impossible for a 12.91 g, 0.25 in winch (a
// point mass at 0.25 in gives 5.2e-7 kg·m²); it reads as 0.66164 kg·mm². Only used when a user sets
// it.
inline constexpr double kThesisPrintedWinchInertiaKgM2 = 0.66164;
// The same number read as kg·mm² (the plausible Solidworks value).
inline constexpr double kThesisWinchInertiaAsKgMm2 = 0.66164e-6;

// Looks a motor preset up by name ("odrive_d6374", "odrive_d6374_datasheet_rs").
std::optional<MotorParams> MotorPreset(const std::string& name);

}  // namespace cablessail::engine::motor
