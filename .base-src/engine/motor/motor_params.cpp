#include "engine/motor/motor_params.hpp"

#include <cmath>

namespace cablessail::engine::motor {

namespace {

void RequirePositive(FieldErrors& out, const char* path, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) out.push_back({path, "must be > 0"});
}
void RequireNonNegative(FieldErrors& out, const char* path, double v) {
  if (!std::isfinite(v) || !(v >= 0.0)) out.push_back({path, "must be >= 0"});
}

}  // namespace

double TorqueConstantFromKv(double kv_rpm_per_v) {
  return 1.5 * (1.0 / std::sqrt(3.0)) * (60.0 / (2.0 * kPi)) / kv_rpm_per_v;
}

FieldErrors FrictionParams::Validate() const {
  FieldErrors e;
  RequireNonNegative(e, "/viscous_nm_s", viscous_nm_s);
  RequireNonNegative(e, "/coulomb_nm", coulomb_nm);
  RequireNonNegative(e, "/static_max_nm", static_max_nm);
  if (std::isfinite(static_max_nm) && std::isfinite(coulomb_nm) && static_max_nm < coulomb_nm) {
    e.push_back(
        {"/static_max_nm", "must be >= coulomb_nm (breakaway torque below kinetic friction)"});
  }
  return e;
}

double WinchParams::InertiaKgM2() const {
  if (inertia_kg_m2) return *inertia_kg_m2;
  const double ro = OuterRadiusM();
  return 0.5 * mass_kg * (ro * ro + bore_radius_m * bore_radius_m);
}

FieldErrors WinchParams::Validate() const {
  FieldErrors e;
  RequirePositive(e, "/radius_m", radius_m);
  RequireNonNegative(e, "/mass_kg", mass_kg);
  RequireNonNegative(e, "/outer_radius_m", outer_radius_m);
  RequireNonNegative(e, "/bore_radius_m", bore_radius_m);
  if (outer_radius_m > 0.0 && outer_radius_m < radius_m) {
    e.push_back({"/outer_radius_m", "must be 0 (use radius_m) or >= radius_m"});
  }
  if (std::isfinite(bore_radius_m) && bore_radius_m >= OuterRadiusM()) {
    e.push_back({"/bore_radius_m", "must be < the outer radius"});
  }
  if (inertia_kg_m2) RequireNonNegative(e, "/inertia_kg_m2", *inertia_kg_m2);
  return e;
}

double MotorParams::FluxLinkageWb() const {
  return torque_constant_nm_per_a / (1.5 * static_cast<double>(pole_pairs));
}

double MotorParams::BackEmfConstantVSPerRad() const { return 2.0 / 3.0 * torque_constant_nm_per_a; }

double MotorParams::MaxPhaseVoltageV() const { return max_voltage_v / std::sqrt(3.0); }

FieldErrors MotorParams::Validate() const {
  FieldErrors e;
  if (!(std::isfinite(kv_rpm_per_v) && kv_rpm_per_v >= 0.0)) {
    e.push_back({"/kv_rpm_per_v", "must be >= 0 (0: not given, KT is used directly)"});
  }
  RequirePositive(e, "/torque_constant_nm_per_a", torque_constant_nm_per_a);
  RequirePositive(e, "/resistance_ohm", resistance_ohm);
  RequirePositive(e, "/inductance_d_h", inductance_d_h);
  RequirePositive(e, "/inductance_q_h", inductance_q_h);
  if (pole_pairs < 1) e.push_back({"/pole_pairs", "must be >= 1"});
  RequirePositive(e, "/rotor_inertia_kg_m2", rotor_inertia_kg_m2);
  RequirePositive(e, "/max_current_a", max_current_a);
  RequirePositive(e, "/max_voltage_v", max_voltage_v);
  AppendErrors(e, "/friction", friction.Validate());
  return e;
}

MotorParams OdriveD6374(ResistanceSource resistance) {
  MotorParams m;
  m.name = resistance == ResistanceSource::kMeasured ? "odrive_d6374" : "odrive_d6374_datasheet_rs";
  m.kv_rpm_per_v = 150.0;
  m.torque_constant_nm_per_a = TorqueConstantFromKv(m.kv_rpm_per_v);
  m.resistance_ohm = resistance == ResistanceSource::kMeasured ? 0.044 : 0.039;
  m.inductance_d_h = 23.77e-6;
  m.inductance_q_h = 23.77e-6;
  m.pole_pairs = 7;
  m.rotor_inertia_kg_m2 = 1e-4;
  m.max_current_a = 70.0;
  m.max_voltage_v = 48.0;
  m.friction.viscous_nm_s = 1.4152e-4;
  m.friction.coulomb_nm = 0.0598;
  m.friction.static_max_nm = 0.0687;
  m.provenance = {
      {"kv_rpm_per_v", "ODrive D6374 datasheet (thesis Table 5.2)"},
      {"torque_constant_nm_per_a", "derived from KV by Eq 5.1 (thesis Table 5.3: 0.0551)"},
      {"resistance_ohm", resistance == ResistanceSource::kMeasured
                             ? "measured at ODrive calibration, 44 mOhm (thesis Table 5.3)"
                             : "datasheet, 39 mOhm (thesis Table 5.2)"},
      {"inductance_d_h", "measured phase-neutral at ODrive calibration (thesis Table 5.3), Ld = L"},
      {"inductance_q_h", "measured phase-neutral at ODrive calibration (thesis Table 5.3), Lq = L"},
      {"pole_pairs", "12N14P: 14 magnet poles = 7 pole pairs (thesis Table 5.2)"},
      {"rotor_inertia_kg_m2", "ODrive, approximately 1e-4 kg m^2 (thesis §5.3)"},
      {"max_current_a", "datasheet (thesis Table 5.2)"},
      {"max_voltage_v", "datasheet, V_LL,pk (thesis Table 5.2)"},
      {"friction.static_max_nm", "mean of 3 breakaway trials (thesis Table 5.4)"},
      {"friction.viscous_nm_s", "least-squares fit of 6 kinetic trials (thesis Table 5.6)"},
      {"friction.coulomb_nm", "least-squares fit of 6 kinetic trials (thesis Table 5.6)"},
  };
  return m;
}

WinchParams ThesisWinch() { return WinchParams{}; }

std::optional<MotorParams> MotorPreset(const std::string& name) {
  if (name == "odrive_d6374") return OdriveD6374(ResistanceSource::kMeasured);
  if (name == "odrive_d6374_datasheet_rs") return OdriveD6374(ResistanceSource::kDatasheet);
  return std::nullopt;
}

}  // namespace cablessail::engine::motor
