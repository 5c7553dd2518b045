// Work budgets: a spec whose fields are each in range but whose product is hours of work (or a
// result SQLite cannot store) is a 422 naming the limit, at submission.
#include <gtest/gtest.h>

#include "jobs/core/work_budget.hpp"
#include "jobs/queue/service.hpp"
#include "tests/support/kind_requests.hpp"

namespace cablessail {
namespace {

using testing::ErrorsOf;

TEST(WorkBudget, TheIssuesSweepIsRefusedNamingTheLimit) {
  // 100,000 points × 4 models × 20 radii: 8 million solves, ~1.2 GB of result.
  nlohmann::json radii = nlohmann::json::array();
  for (int i = 0; i < 20; ++i) radii.push_back(0.001 + 0.0001 * i);
  const auto errors = ErrorsOf({{"kind", "tension_sweep"},
                                {"spec",
                                 {{"boom", {{"preset", "solar_cruiser"}}},
                                  {"models", {"cc", "ccsub", "cosserat", "prb"}},
                                  {"tension_n", {{"from", 0}, {"to", 85}, {"points", 100000}}},
                                  {"cable_radii_m", radii}}}});
  ASSERT_EQ(errors.count("/spec/tension_n/points"), 1u);
  EXPECT_NE(errors.at("/spec/tension_n/points").find("<= 200000"), std::string::npos)
      << errors.at("/spec/tension_n/points");
}

TEST(WorkBudget, LargeButBoundedSpecsPass) {
  EXPECT_TRUE(ErrorsOf({{"kind", "tension_sweep"},
                        {"spec",
                         {{"boom", {{"preset", "solar_cruiser"}}},
                          {"models", {"cc", "ccsub"}},
                          {"tension_n", {{"from", 0}, {"to", 85}, {"points", 100000}}}}}})
                  .empty());
}

TEST(WorkBudget, MotorRunOutputRowsAndTrainingAndSailAreBounded) {
  auto e = ErrorsOf(R"({"kind": "motor_run", "spec": {"duration_s": 3600, "output_dt_s": 0.001}})");
  EXPECT_EQ(e.count("/spec/output_dt_s"), 1u);
  e = ErrorsOf(R"({"kind": "nn_fk", "spec": {"boom": {"preset": "solar_cruiser"},
      "model": "ccsub", "optimizer": "adam", "seed": 1,
      "samples": 1000000, "layers": 3, "nodes": 100, "epochs": 10000}})");
  EXPECT_EQ(e.count("/spec/epochs"), 1u);
  e = ErrorsOf(R"({"kind": "mission_check", "spec": {"spacecraft": "solar_cruiser",
      "control": "attitude", "elements": 100000, "curve_points": 1001}})");
  EXPECT_EQ(e.count("/spec/elements"), 1u);
}

// A sweep's work is its points' shares of the per-job budget (--max-sweep-work): the default
// admits the 100,000-point mission_check grid at default resolution and refuses 1,000 points at
// the per-job budget.
TEST(WorkBudget, TheDefaultSweepWorkAdmitsTheMissionGridNotAThousandFullJobs) {
  const auto* kind = jobs::BuiltinKinds().Find("mission_check");
  engine::FieldErrors errors;
  const auto spec = kind->Normalize(
      nlohmann::json::parse(R"({"spacecraft": "solar_cruiser", "roll_method": "none"})"), errors);
  ASSERT_TRUE(spec) << errors[0].path << " " << errors[0].message;
  const double point = jobs::JobWork("mission_check", *spec);
  EXPECT_NEAR(point, 580.0 * 21 / 5e6, 1e-12);
  EXPECT_LE(100000 * point, jobs::kDefaultMaxSweepWork);
  auto full = *spec;
  full["elements"] = 100000;
  full["curve_points"] = 50;
  EXPECT_DOUBLE_EQ(jobs::JobWork("mission_check", full), 1.0);
  EXPECT_TRUE(jobs::CheckWorkBudget("mission_check", full).empty());
  EXPECT_GT(1000 * jobs::JobWork("mission_check", full), jobs::kDefaultMaxSweepWork);
  EXPECT_EQ(jobs::JobWork("poly_fit", nlohmann::json::object()), 0.0);
}

TEST(WorkBudget, SearchEvaluationsFollowTheServersLimit) {
  const auto spec = nlohmann::json::parse(R"({"max_evaluations": 600, "evaluate": [{}, {}]})");
  EXPECT_TRUE(jobs::CheckWorkBudget("design_search", spec, jobs::WorkLimits{1200}).empty());
  const auto errors = jobs::CheckWorkBudget("design_search", spec, jobs::WorkLimits{1199});
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/max_evaluations");
  EXPECT_NE(errors[0].message.find("1200 runs; must be <= 1199 (--max-search-evaluations)"),
            std::string::npos)
      << errors[0].message;
}

}  // namespace
}  // namespace cablessail
