#include <gtest/gtest.h>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"

namespace cablessail::jobs {
namespace {

std::variant<JobRequest, Problem> Parse(const json& request) {
  return ParseJobRequest(request, BuiltinKinds());
}

std::map<std::string, std::string> ErrorsOf(const json& request) {
  std::map<std::string, std::string> out;
  auto parsed = Parse(request);
  if (auto* p = std::get_if<Problem>(&parsed)) {
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}

json RunOk(const json& request) {
  auto parsed = Parse(request);
  EXPECT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& r = std::get<JobRequest>(parsed);
  auto outcome = r.kind->Run(r.spec, RunContext{});
  EXPECT_TRUE(outcome.result) << outcome.error.detail;
  engine::FieldErrors errors;
  r.kind->result_schema().Validate(*outcome.result, errors);
  EXPECT_TRUE(errors.empty()) << errors[0].path << ": " << errors[0].message;
  return *outcome.result;
}

// A model outside the regime where it holds says so in the summary, not only in the verdict
// (issue 25: a quarter-turn helical tendon on ccsub twists the boom the wrong way).
TEST(BoomStaticsKind, SummaryCarriesTheVerdictsWarning) {
  const json helical = {
      {"kind", "boom_statics"},
      {"spec",
       {{"boom", {{"preset", "solar_cruiser"}}},
        {"model", "ccsub"},
        {"tendons", {{{"routing", "helical"}, {"helical_turns", 0.25}, {"tension_n", 100}}}}}}};
  const auto r = RunOk(helical);
  const auto summary = r["summary"].get<std::string>();
  EXPECT_NE(summary.find("warning: helical tendon under a bend"), std::string::npos) << summary;
  const auto direct =
      RunOk({{"kind", "boom_statics"},
             {"spec",
              {{"boom", {{"preset", "solar_cruiser"}}}, {"tendons", {{{"tension_n", 84.5198}}}}}}});
  EXPECT_EQ(direct["summary"].get<std::string>().find("warning"), std::string::npos);
}

TEST(BoomJson, PresetExpandsToExplicitNumbersWithOverrides) {
  auto parsed = Parse(
      {{"kind", "boom_statics"},
       {"spec",
        {{"boom",
          {{"preset", "solar_cruiser"}, {"disk_count", 10}, {"section", {{"i_yy_m4", 6e-10}}}}}}}});
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& boom = std::get<JobRequest>(parsed).spec["boom"];
  EXPECT_EQ(boom["preset"], "solar_cruiser");
  EXPECT_EQ(boom["length_m"], 29.0);
  EXPECT_EQ(boom["disk_count"], 10);
  EXPECT_EQ(boom["section"]["i_yy_m4"], 6e-10);
  EXPECT_NEAR(boom["section"]["i_xx_m4"].get<double>(), 717.57738e-12, 1e-20)
      << "kept from the preset";
  EXPECT_EQ(boom["material"]["youngs_modulus_pa"], 173e9);
  EXPECT_EQ(boom["material"]["name"], "im7_977_2");
}

TEST(BoomJson, ExplicitBoomNeedsEveryField) {
  auto e = ErrorsOf({{"kind", "boom_statics"}, {"spec", {{"boom", {{"length_m", 2.0}}}}}});
  EXPECT_EQ(e["/spec/boom/disk_count"], "is required (no preset given)");
  EXPECT_EQ(e["/spec/boom/section"], "is required (no preset given)");
  EXPECT_EQ(e["/spec/boom/material"], "is required (no preset given)");
  auto parsed = Parse({{"kind", "boom_statics"},
                       {"spec",
                        {{"boom",
                          {{"length_m", 1.0},
                           {"disk_count", 5},
                           {"cable_radius_m", 0.01},
                           {"section", {{"shape", "solid_rod"}, {"diameter_m", 0.01}}},
                           {"material", {{"preset", "polycarbonate"}}}}}}}});
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  EXPECT_NEAR(std::get<JobRequest>(parsed).spec["boom"]["section"]["i_yy_m4"].get<double>(),
              3.14159265358979 * 1e-8 / 64, 1e-20);
  e = ErrorsOf(
      {{"kind", "boom_statics"},
       {"spec",
        {{"boom",
          {{"preset", "solar_cruiser"},
           {"section",
            {{"shape", "hollow_disk"}, {"outer_radius_m", 0.01}, {"inner_radius_m", 0.02}}}}}}}});
  EXPECT_EQ(e["/spec/boom/section/inner_radius_m"], "must be < outer_radius_m");
}

TEST(BoomJson, BadSpecsNameTheField) {
  auto e = ErrorsOf({{"kind", "boom_statics"},
                     {"spec", {{"boom", {{"preset", "solar_cruiser"}, {"disk_count", 0}}}}}});
  EXPECT_EQ(e["/spec/boom/disk_count"], "must be >= 1");
  e = ErrorsOf({{"kind", "boom_statics"}, {"spec", {{"boom", {{"preset", "nope"}}}}}});
  EXPECT_EQ(e.count("/spec/boom/preset"), 1u);
  e = ErrorsOf(
      {{"kind", "boom_statics"},
       {"spec", {{"boom", {{"preset", "solar_cruiser"}}}, {"tendons", {{{"tension_n", -1}}}}}}});
  EXPECT_EQ(e["/spec/tendons/0/tension_n"], "must be >= 0");
  e = ErrorsOf(
      {{"kind", "boom_statics"},
       {"spec", {{"boom", {{"preset", "solar_cruiser"}}}, {"gravity_m_s2", {0, 0, -9.81}}}}});
  EXPECT_EQ(e.size(), 1u) << "the NASA TRAC preset has no area, so gravity needs one";
  e = ErrorsOf({{"kind", "tension_sweep"},
                {"spec",
                 {{"boom", {{"preset", "solar_cruiser"}}},
                  {"tension_n", {{"from", 10}, {"to", 5}, {"points", 3}}}}}});
  EXPECT_EQ(e["/spec/tension_n/to"], "must be >= from");
}

TEST(BoomStaticsKind, SolvesAThesisPoint) {
  const auto r =
      RunOk({{"kind", "boom_statics"},
             {"spec",
              {{"boom", {{"preset", "solar_cruiser"}}}, {"tendons", {{{"tension_n", 84.5198}}}}}}});
  EXPECT_TRUE(r["verdict"]["converged"].get<bool>());
  EXPECT_NEAR(r["tip_deflection_m"].get<double>(), 8.0087, 0.03 * 8.0087);  // thesis Table 2.7
  EXPECT_NEAR(r["tendon_displacement_m"][0].get<double>(), 0.0123, 0.03 * 0.0123);
  EXPECT_GT(r["pose"][0].get<double>(), 0.0) << "a 0 deg tendon bends toward +x1";
  EXPECT_EQ(r["disks_m"].size(), 20u);
}

TEST(BoomStaticsKind, NonConvergenceFailsTheJob) {
  auto parsed = Parse({{"kind", "boom_statics"},
                       {"spec",
                        {{"boom", {{"preset", "solar_cruiser"}}},
                         {"model", "cc"},
                         {"tendons", {{{"tension_n", 5000}}}}}}});
  const auto& r = std::get<JobRequest>(parsed);
  const auto outcome = r.kind->Run(r.spec, RunContext{});
  EXPECT_FALSE(outcome.result);
  EXPECT_EQ(outcome.error.reason, "did_not_converge");
}

// prb on the polycarbonate rod at 190 N, beyond the 4-disk span's buckling load: guided at the
// joints (default) it solves; straight from disk to disk the job fails and says why.
TEST(BoomStaticsKind, PrbRoutingOption) {
  const json spec = {{"boom", {{"preset", "polycarbonate_rod_3ft"}}},
                     {"model", "prb"},
                     {"tendons", {{{"tension_n", 190.0}}}}};
  const auto r = RunOk({{"kind", "boom_statics"}, {"spec", spec}});
  EXPECT_TRUE(r["verdict"]["converged"].get<bool>());
  json disks_only = spec;
  disks_only["options"] = {{"prb_routing", "disks_only"}};
  auto parsed = Parse({{"kind", "boom_statics"}, {"spec", disks_only}});
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& req = std::get<JobRequest>(parsed);
  const auto outcome = req.kind->Run(req.spec, RunContext{});
  EXPECT_FALSE(outcome.result);
  EXPECT_EQ(outcome.error.reason, "did_not_converge");
  EXPECT_NE(outcome.error.detail.find("buckles between disks"), std::string::npos)
      << outcome.error.detail;
  json bad = spec;
  bad["options"] = {{"prb_routing", "sideways"}};
  EXPECT_EQ(ErrorsOf({{"kind", "boom_statics"}, {"spec", bad}}).count("/spec/options/prb_routing"),
            1u);
}

TEST(TensionSweepKind, AscendingRowsPerModelAndRadius) {
  const auto r = RunOk(
      {{"kind", "tension_sweep"},
       {"spec",
        {{"boom", {{"preset", "solar_cruiser"}}},
         {"models", {"ccsub", "cc"}},
         {"cable_radii_m", {0.02, 0.04}},
         {"tension_n", {{"from", 0}, {"to", 85}, {"points", 21}, {"spacing", "chebyshev"}}}}}});
  ASSERT_EQ(r["sweeps"].size(), 4u);
  for (const auto& sweep : r["sweeps"]) {
    EXPECT_EQ(sweep["converged_points"], 21);
    const auto& rows = sweep["table"]["rows"];
    for (size_t i = 1; i < rows.size(); ++i) {
      EXPECT_LT(rows[i - 1][0].get<double>(), rows[i][0].get<double>());
      EXPECT_LT(rows[i - 1][2].get<double>(), rows[i][2].get<double>())
          << "deflection grows with tension";
    }
  }
  // Doubling the cable radius doubles the tendon moment: a larger deflection at the same tension.
  EXPECT_GT(r["sweeps"][1]["table"]["rows"][20][2].get<double>(),
            r["sweeps"][0]["table"]["rows"][20][2].get<double>());
}

TEST(TensionSweepKind, UnconvergedPointsAreNullRowsNotNaN) {
  const auto r = RunOk({{"kind", "tension_sweep"},
                        {"spec",
                         {{"boom", {{"preset", "solar_cruiser"}}},
                          {"models", {"cc"}},
                          {"tension_n", {{"from", 0}, {"to", 5000}, {"points", 11}}}}}});
  const auto& sweep = r["sweeps"][0];
  EXPECT_LT(sweep["converged_points"].get<int>(), 11);
  EXPECT_TRUE(sweep["first_failure"].is_string());
  const auto& last = sweep["table"]["rows"][10];
  EXPECT_TRUE(last[1].is_null());
  EXPECT_EQ(last[10], false);
}

}  // namespace
}  // namespace cablessail::jobs
