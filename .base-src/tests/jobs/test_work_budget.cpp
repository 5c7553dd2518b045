// Work budgets: a spec whose fields are each in range but whose product is hours of work (or a
// result SQLite cannot store) is a 422 naming the limit, at submission.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace cablessail
