#include <gtest/gtest.h>

#include "jobs/core/canonical.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"

namespace cablessail::jobs {
namespace {

const JobKind& Kind() { return *BuiltinKinds().Find("mission_check"); }

std::map<std::string, std::string> ErrorsOf(const std::string& spec) {
  auto parsed = ParseJobRequest(json::parse(R"({"kind": "mission_check", "spec": )" + spec + "}"),
                                BuiltinKinds());
  std::map<std::string, std::string> out;
  if (auto* p = std::get_if<Problem>(&parsed)) {
    EXPECT_EQ(StoredStatus(p->code), 422);
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}

TEST(MissionCheckKind, RejectsBadInputWithFieldPaths) {
  auto e = ErrorsOf(
      R"({"spacecraft": {"sail_area_m2": -5, "boom": {"preset": "solar_cruiser"}, "spreader_length_m": 0.1}})");
  EXPECT_EQ(e["/spec/spacecraft/sail_area_m2"], "must be > 0");
  e = ErrorsOf(
      R"({"spacecraft": "solar_cruiser", "requirements": {"cases": [{"sia_deg": 90, "roll_torque_nm": 1e-5, "pitch_yaw_torque_nm": 1e-3}]}})");
  EXPECT_EQ(e["/spec/requirements/cases/0/sia_deg"], "must be < 90");
  e = ErrorsOf(R"({"spacecraft": "voyager"})");
  EXPECT_NE(e["/spec/spacecraft"].find("unknown spacecraft 'voyager'"), std::string::npos);
  e = ErrorsOf(R"({"spacecraft": {"preset": "voyager"}})");
  EXPECT_EQ(e.count("/spec/spacecraft/preset"), 1u);
  e = ErrorsOf(R"({"film": "mylar"})");
  EXPECT_NE(e["/spec/film"].find("unknown film preset 'mylar'"), std::string::npos);
  e = ErrorsOf(R"({"requirements": "nasa_1999"})");
  EXPECT_NE(e["/spec/requirements"].find("unknown requirement set"), std::string::npos);
  e = ErrorsOf(R"({"spacecraft": {"sail_area_m2": 100, "boom": {"preset": "solar_cruiser"},
                   "spreader_length_m": 0.1}})");
  EXPECT_NE(e["/spec/requirements"].find("custom spacecraft"), std::string::npos);
  e = ErrorsOf(R"({"spacecraft": {"preset": "solar_cruiser", "boom": {"length_m": 31}}})");
  EXPECT_EQ(e.count("/spec/spacecraft/boom/length_m"), 1u);
  e = ErrorsOf(R"({"elements": 0, "colour": "red"})");
  EXPECT_EQ(e.count("/spec/elements"), 1u);
  EXPECT_EQ(e["/spec/colour"], "is not a known field");
  e = ErrorsOf(R"({"spacecraft": {"preset": "solar_cruiser", "spreader_length_m": 40}})");
  EXPECT_EQ(e["/spec/spacecraft/spreader_length_m"], "must be shorter than the boom");
}

TEST(MissionCheckKind, NormalizesPresetsIntoNumbers) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(json::parse(R"({"spacecraft": "solar_polar_imager"})"), errors);
  ASSERT_TRUE(n) << errors[0].path << " " << errors[0].message;
  const json& s = *n;
  EXPECT_EQ(s["spacecraft"]["preset"], "solar_polar_imager");
  EXPECT_EQ(s["spacecraft"]["boom"]["length_m"], 59.0);
  EXPECT_EQ(s["spacecraft"]["spreader_length_m"], 0.6);
  EXPECT_EQ(s["film"]["r"], 0.88);
  EXPECT_EQ(s["requirements"]["name"], "combined");
  EXPECT_EQ(s["requirements"]["cases"][1]["pitch_yaw_torque_nm"], 4.7e-2);
  EXPECT_EQ(s["include_transverse_force"], true);
  // Normalising the normalised spec changes nothing (same job, same hash).
  engine::FieldErrors again;
  auto n2 = Kind().Normalize(s, again);
  ASSERT_TRUE(n2) << again[0].path << " " << again[0].message;
  EXPECT_EQ(SpecHash("mission_check", *n2), SpecHash("mission_check", s));
  // Exact Eq 2.3 length.
  auto exact = Kind().Normalize(
      json::parse(R"({"spacecraft": "solar_cruiser", "boom_length": "exact"})"), errors);
  ASSERT_TRUE(exact);
  EXPECT_NEAR((*exact)["spacecraft"]["boom"]["length_m"].get<double>(), 28.7228, 1e-4);
}

TEST(MissionCheckKind, BoomFieldsOnASpacecraftPresetOverrideItsBoom) {
  // What a sweep over /spacecraft/boom/cable_radius_m of either craft sends.
  engine::FieldErrors errors;
  auto partial = Kind().Normalize(
      json::parse(
          R"({"spacecraft": {"preset": "solar_polar_imager", "boom": {"cable_radius_m": 0.03}}})"),
      errors);
  ASSERT_TRUE(partial) << errors[0].path << " " << errors[0].message;
  auto full = Kind().Normalize(json::parse(R"({"spacecraft": {"preset": "solar_polar_imager",
      "boom": {"preset": "solar_polar_imager", "cable_radius_m": 0.03}}})"),
                               errors);
  ASSERT_TRUE(full);
  EXPECT_EQ((*partial)["spacecraft"]["boom"]["cable_radius_m"], 0.03);
  EXPECT_EQ((*partial)["spacecraft"]["boom"]["length_m"], 59.0);
  EXPECT_EQ(SpecHash("mission_check", *partial), SpecHash("mission_check", *full));
}

TEST(MissionCheckKind, RunsAndMatchesItsResultSchema) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(
      json::parse(
          R"({"spacecraft": "solar_cruiser", "include_transverse_force": false, "curve_points": 6, "roll_method": "simplified"})"),
      errors);
  ASSERT_TRUE(n);
  int calls = 0;
  RunContext context;
  context.progress = [&](double) { return ++calls > 0; };
  const auto outcome = Kind().Run(*n, context);
  ASSERT_TRUE(outcome.result) << outcome.error.detail;
  const json& r = *outcome.result;
  EXPECT_EQ(r["outcome"], "pass");
  EXPECT_EQ(r["binding"]["pitch_yaw"], "sia35_clock90");
  EXPECT_EQ(r["binding"]["roll"], "sia35");
  EXPECT_NEAR(r["required_tension_n"].get<double>(), 84.5198, 0.03 * 84.5198);
  EXPECT_NEAR(r["required_twist_deg"].get<double>(), 5.9, 0.06 * 5.9);
  EXPECT_EQ(r["sail_area_used_m2"], 1682.0);
  EXPECT_EQ(r["pitch_yaw"].size(), 3u);
  EXPECT_EQ(r["pitch_yaw"][0]["curve"]["rows"].size(), 6u);
  EXPECT_EQ(r["pitch_yaw"][0]["curve"]["columns"][0], "tension_n");
  EXPECT_GT(calls, 10);
  engine::FieldErrors result_errors;
  Kind().result_schema().Validate(r, result_errors);
  EXPECT_TRUE(result_errors.empty()) << result_errors[0].path << " " << result_errors[0].message;
}

// Each case says how its root was found; "brent" asks for the model every time, and an unknown
// method is a 422 naming the field.
TEST(MissionCheckKind, EachCaseSaysHowItsRootWasFound) {
  auto run = [](const std::string& spec) {
    engine::FieldErrors errors;
    auto n = Kind().Normalize(json::parse(spec), errors);
    EXPECT_TRUE(n);
    const auto outcome = Kind().Run(*n, RunContext{});
    EXPECT_TRUE(outcome.result) << outcome.error.detail;
    engine::FieldErrors result_errors;
    Kind().result_schema().Validate(*outcome.result, result_errors);
    EXPECT_TRUE(result_errors.empty()) << result_errors[0].path << " " << result_errors[0].message;
    return *outcome.result;
  };
  const json fast = run(R"({"spacecraft": "solar_cruiser", "roll_method": "trapezoid"})");
  const json exact = run(
      R"({"spacecraft": "solar_cruiser", "roll_method": "trapezoid", "root_finding": "brent"})");
  for (const char* group : {"pitch_yaw", "roll"}) {
    for (size_t i = 0; i < fast[group].size(); ++i) {
      EXPECT_EQ(fast[group][i]["root_finding"], "interpolated") << group << i;
      EXPECT_EQ(fast[group][i]["verdict"]["iterations"], 0);
      EXPECT_EQ(exact[group][i]["root_finding"], "brent") << group << i;
      EXPECT_GT(exact[group][i]["verdict"]["iterations"].get<int>(), 0);
    }
  }
  EXPECT_NEAR(fast["required_tension_n"].get<double>(), exact["required_tension_n"].get<double>(),
              1e-6);
  EXPECT_LT(fast["statics_solves"].get<int>(), exact["statics_solves"].get<int>());
  // Unreachable cases have no root, and say so with null.
  const json unreachable =
      run(R"({"spacecraft": "solar_cruiser", "max_tension_n": 20, "roll_method": "none"})");
  EXPECT_TRUE(unreachable["pitch_yaw"][1]["root_finding"].is_null());
  EXPECT_EQ(ErrorsOf(R"({"root_finding": "newton"})").count("/spec/root_finding"), 1u);
}

TEST(MissionCheckKind, UnreachableIsAFailOutcomeWithNulls) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(
      json::parse(
          R"({"spacecraft": "solar_cruiser", "max_tension_n": 20, "curve_points": 3, "roll_method": "none"})"),
      errors);
  ASSERT_TRUE(n);
  const auto outcome = Kind().Run(*n, RunContext{});
  ASSERT_TRUE(outcome.result) << outcome.error.detail;
  const json& r = *outcome.result;
  EXPECT_EQ(r["outcome"], "fail");
  EXPECT_TRUE(r["required_tension_n"].is_null());
  EXPECT_LT(r["pitch_yaw"][1]["margin_at_limit"].get<double>(), 2.0);
  EXPECT_TRUE(r["roll"].empty());
  EXPECT_TRUE(r["binding"]["roll"].is_null());
  engine::FieldErrors result_errors;
  Kind().result_schema().Validate(r, result_errors);
  EXPECT_TRUE(result_errors.empty());
}

TEST(MissionCheckKind, OtherSrpModelsAndExactLengthRun) {
  for (
      const char* spec :
      {R"({"srp_model": "ideal", "eta": 1.8, "curve_points": 4, "roll_method": "none"})",
       R"({"srp_model": "specular_diffuse", "curve_points": 4, "roll_method": "none"})",
       R"({"spacecraft": "solar_polar_imager", "boom_length": "exact", "curve_points": 4,
               "requirements": "sbir_2022", "roll_method": "simplified"})",
       R"({"spacecraft": {"name": "small", "sail_area_m2": 200, "boom": {"preset": "solar_cruiser"},
               "spreader_length_m": 0.1, "film": {"r": 0.9, "s": 0.9, "bf": 0.79, "bb": 0.67,
               "ef": 0.025, "eb": 0.27}}, "requirements": {"cases": [{"sia_deg": 0,
               "roll_torque_nm": 1e-6, "pitch_yaw_torque_nm": 1e-5}]}, "curve_points": 4})"}) {
    engine::FieldErrors errors;
    auto n = Kind().Normalize(json::parse(spec), errors);
    ASSERT_TRUE(n) << spec << ": " << errors[0].path << " " << errors[0].message;
    const auto outcome = Kind().Run(*n, RunContext{});
    ASSERT_TRUE(outcome.result) << outcome.error.detail;
    const json& r = *outcome.result;
    EXPECT_EQ(r["outcome"], "pass") << r["summary"];
    engine::FieldErrors result_errors;
    Kind().result_schema().Validate(r, result_errors);
    EXPECT_TRUE(result_errors.empty()) << spec;
    if ((*n)["srp_model"] == "specular_diffuse") {
      EXPECT_NEAR((*n)["rho_specular"].get<double>(), 0.88 * 0.89, 1e-12);
    }
    if ((*n)["boom_length"] == "exact") {
      EXPECT_NEAR(r["sail_area_used_m2"].get<double>(), 7000.0, 1e-9);
      EXPECT_EQ(r["pitch_yaw"][1]["case"], "sia17_clock90");
    }
    if ((*n)["spacecraft"].contains("name")) {
      EXPECT_EQ(r["spacecraft"], "small");
      EXPECT_NEAR(r["boom_length_m"].get<double>(), 10.0, 1e-12);  // sqrt(200 / 2)
    }
  }
}

TEST(MissionCheckKind, StopsWhenProgressSaysSo) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(json::parse(R"({"spacecraft": "solar_cruiser"})"), errors);
  RunContext context;
  context.progress = [](double) { return false; };
  const auto outcome = Kind().Run(*n, context);
  EXPECT_FALSE(outcome.result);
  EXPECT_TRUE(outcome.cancelled);
}

}  // namespace
}  // namespace cablessail::jobs

namespace cablessail::jobs {
namespace {

// Issue 9, item 9: a custom spacecraft given by sail_area_m2 and an explicit boom without
// length_m was refused as "length_m is required" (the length comes from Eq 2.3).
TEST(MissionCheckKind, ExplicitBoomTakesItsLengthFromTheArea) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(json::parse(R"({"spacecraft": {"name": "explicit", "sail_area_m2": 1650,
      "boom": {"disk_count": 20, "cable_radius_m": 0.02, "section": {"preset": "nasa_trac"},
               "material": {"preset": "im7_977_2"}}, "spreader_length_m": 0.15},
      "requirements": {"cases": [{"sia_deg": 0, "roll_torque_nm": 0, "pitch_yaw_torque_nm": 1e-4}]},
      "roll_method": "none", "curve_points": 4})"),
                            errors);
  ASSERT_TRUE(n) << errors[0].path << " " << errors[0].message;
  EXPECT_EQ((*n)["spacecraft"]["boom"]["length_m"], 29.0);
}

// The envelope requirement set over the kind: every case names its set; the binding one is
// SBIR's 17 deg case for SPI stabilisation.
TEST(MissionCheckKind, EnvelopeNamesTheBindingSet) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(json::parse(R"({"spacecraft": "solar_polar_imager",
      "control": "stabilization", "requirements": "envelope", "roll_method": "none"})"),
                            errors);
  ASSERT_TRUE(n) << errors[0].path << " " << errors[0].message;
  EXPECT_EQ((*n)["requirements"]["cases"][1]["from"], "sbir_2022");
  const auto outcome = Kind().Run(*n, RunContext{});
  ASSERT_TRUE(outcome.result) << outcome.error.detail;
  const json& r = *outcome.result;
  EXPECT_EQ(r["binding"]["pitch_yaw"], "sia17_clock0");
  EXPECT_NEAR(r["required_tension_n"].get<double>(), 23.1, 0.1);
  EXPECT_NE(r["summary"].get<std::string>().find("sbir_2022"), std::string::npos);
  engine::FieldErrors result_errors;
  Kind().result_schema().Validate(r, result_errors);
  EXPECT_TRUE(result_errors.empty());
}

}  // namespace
}  // namespace cablessail::jobs
