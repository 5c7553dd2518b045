#include <gtest/gtest.h>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"

namespace cablessail::jobs {
namespace {

std::map<std::string, std::string> ErrorsOf(const json& spec) {
  std::map<std::string, std::string> out;
  auto parsed = ParseJobRequest({{"kind", "motor_run"}, {"spec", spec}}, BuiltinKinds());
  if (auto* p = std::get_if<Problem>(&parsed)) {
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}

json RunSpec(const json& spec) {
  auto parsed = ParseJobRequest({{"kind", "motor_run"}, {"spec", spec}}, BuiltinKinds());
  EXPECT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& r = std::get<JobRequest>(parsed);
  auto outcome = r.kind->Run(r.spec, RunContext{});
  EXPECT_TRUE(outcome.result) << outcome.error.detail;
  return outcome.result.value_or(json::object());
}

TEST(MotorRunKind, DefaultsAreTheThesisPositionRun) {
  const auto r = RunSpec(json::object());
  // Thesis §5.4 gains in SI units, derived from the ODrive units.
  EXPECT_NEAR(r["controller_gains"]["current_kp_v_per_a"].get<double>(), 0.019672, 1e-6);
  EXPECT_NEAR(r["controller_gains"]["current_ki_v_per_a_s"].get<double>(), 42.639167, 1e-5);
  EXPECT_NEAR(r["controller_gains"]["velocity_kp_a_per_rad_s"].get<double>(), 1.1547, 1e-4);
  EXPECT_NEAR(r["controller_gains"]["velocity_ki_a_per_rad"].get<double>(), 11.547, 1e-3);
  EXPECT_NEAR(r["final"]["position_rad"].get<double>(), 2.4711, 1e-6) << "no steady-state error";
  EXPECT_TRUE(r["settling_time_s"].is_number());
  EXPECT_LT(std::fabs(r["energy_j"]["balance_relative"].get<double>()), 1e-6);
  const auto& columns = r["series"]["columns"];
  EXPECT_EQ(columns[0], "t_s");
  EXPECT_EQ(r["series"]["rows"].size(), 1501u);
  bool safe_current_exceeded = false;
  for (const auto& l : r["limits"]) {
    if (l["name"] == "safe_current") safe_current_exceeded = l["exceeded"];
  }
  EXPECT_TRUE(safe_current_exceeded) << "the Eq 5.42 load needs ~10 A, above the prototype's 7 A";
  engine::FieldErrors errors;
  BuiltinKinds().Find("motor_run")->result_schema().Validate(r, errors);
  EXPECT_TRUE(errors.empty());
}

TEST(MotorRunKind, TorqueModeEndsInsideTheFrictionBand) {
  const auto r =
      RunSpec({{"mode", "torque"}, {"setpoint", {{"current_a", 9.79}}}, {"duration_s", 5}});
  const double kt = r["controller_gains"]["torque_constant_nm_per_a"];
  const double mismatch =
      r["final"]["load_torque_nm"].get<double>() - kt * r["final"]["iq_a"].get<double>();
  EXPECT_LE(std::fabs(mismatch), 0.0687 + 1e-9) << "|Tl - KT iq| <= Bs,max";
}

TEST(MotorRunKind, BoomLoadIsFittedAndWarnsWhenExtrapolated) {
  const auto r = RunSpec({{"load",
                           {{"boom", {{"preset", "solar_cruiser"}}},
                            {"tension_n", {{"from", 0}, {"to", 40}, {"points", 41}}}}},
                          {"duration_s", 4}});
  ASSERT_TRUE(r["load_fit"].is_object());
  EXPECT_LT(r["load_fit"]["rmse_nm"].get<double>(), 1e-4);
  EXPECT_EQ(r["series"]["columns"].back(), "tip_deflection_m");
  bool warned = false;
  for (const auto& w : r["warnings"])
    warned = warned || w.get<std::string>().find("extrapolated") != std::string::npos;
  EXPECT_TRUE(warned) << "2.47 rad of a 0.25 in winch is more cable than 40 N pulls in";
}

TEST(MotorRunKind, StretchRatioFromTable59) {
  const auto r = RunSpec({{"setpoint", {{"position_rad", 2.5133}}},
                          {"cable_stretch_ratio", "table_5_9"},
                          {"duration_s", 4}});
  EXPECT_EQ(r["cable_stretch_ratio"], 0.2917);
  auto e = ErrorsOf({{"setpoint", {{"position_rad", 2.0}}}, {"cable_stretch_ratio", "table_5_9"}});
  EXPECT_EQ(e.count("/spec/cable_stretch_ratio"), 1u);
}

TEST(MotorRunKind, BadInputNamesTheField) {
  auto e = ErrorsOf({{"winch", {{"inertia_kg_m2", -1}}}});
  EXPECT_EQ(e["/spec/winch/inertia_kg_m2"], "must be > 0");
  e = ErrorsOf({{"mode", "turbo"}});
  EXPECT_EQ(e.count("/spec/mode"), 1u);
  e = ErrorsOf({{"duration_s", 0}});
  EXPECT_EQ(e["/spec/duration_s"], "must be > 0");
  e = ErrorsOf({{"mode", "torque"}});
  EXPECT_EQ(e["/spec/setpoint/current_a"], "is required in torque mode");
  e = ErrorsOf({{"load", {{"torque_poly_nm", {0.1}}, {"boom", {{"preset", "solar_cruiser"}}}}}});
  EXPECT_EQ(e["/spec/load"], "give exactly one of torque_poly_nm or boom");
  e = ErrorsOf({{"controller", {{"current", {{"design", "explicit"}}}}}});
  EXPECT_EQ(e["/spec/controller/current/kp_v_per_a"], "is required when design is explicit");
}

TEST(MotorRunKind, ThePrintedWinchInertiaIsReportedHonestly) {
  const auto r = RunSpec({{"winch", {{"inertia_kg_m2", 0.66164}}}, {"duration_s", 5}});
  EXPECT_FALSE(r["controller_gains"]["winch_inertia_from_geometry"].get<bool>());
  EXPECT_TRUE(r["stability"]["computed"].get<bool>());
  EXPECT_FALSE(r["stability"]["stable"].get<bool>())
      << "the notes: with the printed value the position loop is unstable";
}

}  // namespace
}  // namespace cablessail::jobs
