#include <gtest/gtest.h>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "tests/support/kind_requests.hpp"

namespace cablessail::jobs {
namespace {

using cablessail::testing::ErrorsOf;

TEST(PrototypeCompareKind, RejectsBadSpecsWith422) {
  auto e = ErrorsOf(R"({"kind": "prototype_compare", "spec": {"prototype": "nasa"}})");
  EXPECT_EQ(e.count("/spec/prototype"), 1u);
  e = ErrorsOf(R"({"kind": "prototype_compare", "spec": {"prototype": "tape_trac_1m",
      "boom": {"preset": "solar_cruiser"}}})");
  EXPECT_EQ(e["/spec/boom/preset"], "must be the prototype's own preset (tape_trac_1m)");
  e = ErrorsOf(R"({"kind": "prototype_compare", "spec": {"prototype": "tape_trac_1m",
      "set_points_rev": [0.1, -0.2], "winch_radius_m": 0}})");
  EXPECT_EQ(e.count("/spec/set_points_rev/1"), 1u);
  EXPECT_EQ(e.count("/spec/winch_radius_m"), 1u);
}

TEST(PrototypeCompareKind, RodResultHasSimulatedMeasuredAndErrorsPerSetPoint) {
  auto parsed = ParseJobRequest(
      json::parse(R"({"kind": "prototype_compare", "spec": {"prototype": "polycarbonate_rod_3ft",
          "sweep_points": 101}})"),
      BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& request = std::get<JobRequest>(parsed);
  EXPECT_EQ(request.spec["sweep_max_tension_n"], 200.0);
  const auto outcome = BuiltinKinds().Find("prototype_compare")->Run(request.spec, {});
  ASSERT_TRUE(outcome.result.has_value()) << outcome.error.detail;
  const auto& r = *outcome.result;
  engine::FieldErrors schema_errors;
  BuiltinKinds().Find("prototype_compare")->result_schema().Validate(r, schema_errors);
  for (const auto& e : schema_errors) ADD_FAILURE() << e.path << ": " << e.message;
  ASSERT_EQ(r["set_points"].size(), 8u);
  for (const auto& row : r["set_points"]) {
    EXPECT_TRUE(row["measured"].is_object());
    EXPECT_GT(row["error"]["tip_deflection_m"].get<double>(), 0.0);
  }
  EXPECT_EQ(r["at_measured_torques"].size(), 8u);
  EXPECT_EQ(r["cable_stretch"].size(), 8u);
  EXPECT_EQ(r["elastic_cable"]["valid"], true);
  EXPECT_NE(r["data_set"]["provenance"].get<std::string>().find("Table 4.8"), std::string::npos);
}

TEST(PrototypeCompareKind, TapeBoomHasNoMeasurements) {
  auto parsed = ParseJobRequest(
      json::parse(R"({"kind": "prototype_compare", "spec": {"prototype": "tape_trac_2p5m",
          "sweep_points": 101}})"),
      BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto outcome =
      BuiltinKinds().Find("prototype_compare")->Run(std::get<JobRequest>(parsed).spec, {});
  ASSERT_TRUE(outcome.result.has_value()) << outcome.error.detail;
  const auto& r = *outcome.result;
  engine::FieldErrors schema_errors;
  BuiltinKinds().Find("prototype_compare")->result_schema().Validate(r, schema_errors);
  for (const auto& e : schema_errors) ADD_FAILURE() << e.path << ": " << e.message;
  for (const auto& row : r["set_points"]) {
    EXPECT_TRUE(row["measured"].is_null());
    EXPECT_TRUE(row["thesis_simulated"].is_object());
  }
  EXPECT_EQ(r["elastic_cable"]["valid"], false);
  EXPECT_TRUE(r["disagreement"].is_null());
}

}  // namespace
}  // namespace cablessail::jobs
