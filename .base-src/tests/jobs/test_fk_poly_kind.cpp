#include <gtest/gtest.h>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "tests/support/kind_requests.hpp"

namespace cablessail::jobs {
namespace {

using cablessail::testing::ErrorsOf;

TEST(FkPolyKind, RejectsBadSpecsWith422) {
  auto e = ErrorsOf(R"({"kind": "fk_poly", "spec": {"boom": {"preset": "solar_cruiser"},
      "nodes": ["chebyshev", "chebyshev"], "components": ["x1_m", "x1_m"]}})");
  EXPECT_EQ(e["/spec/nodes/1"], "repeats a node set");
  EXPECT_EQ(e["/spec/components/1"], "repeats a component");
  e = ErrorsOf(R"({"kind": "fk_poly", "spec": {"boom": {"preset": "solar_cruiser"},
      "tension_n": {"from": 10, "to": 5}}})");
  EXPECT_EQ(e["/spec/tension_n/to"], "must be > from");
  e = ErrorsOf(R"({"kind": "fk_poly", "spec": {"boom": {"preset": "solar_cruiser"},
      "tension_n": {"points": 4}, "orders": [6]}})");
  EXPECT_EQ(e["/spec/tension_n/points"], "must be >= 7 (highest order + 1)");
  e = ErrorsOf(R"({"kind": "fk_poly", "spec": {"boom": {"preset": "solar_cruiser"},
      "components": ["x9"], "colour": 1}})");
  EXPECT_EQ(e.count("/spec/components/0"), 1u);
  EXPECT_EQ(e.count("/spec/colour"), 1u);
  e = ErrorsOf(
      R"({"kind": "fk_poly", "spec": {"boom": {"preset": "solar_cruiser", "length_m": -1}}})");
  EXPECT_EQ(e.count("/spec/boom/length_m"), 1u);
}

TEST(FkPolyKind, RunsAndReportsFitsInTheInterfaceShape) {
  auto parsed = ParseJobRequest(json::parse(R"({"kind": "fk_poly", "spec": {
      "boom": {"preset": "solar_cruiser"}, "tension_n": {"points": 31}, "orders": [1, 3],
      "validation_points": 20}})"),
                                BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& request = std::get<JobRequest>(parsed);
  EXPECT_EQ(request.spec["model"], "ccsub");
  EXPECT_EQ(request.spec["tension_n"]["to"], 85);
  const auto outcome = BuiltinKinds().Find("fk_poly")->Run(request.spec, {});
  ASSERT_TRUE(outcome.result.has_value()) << outcome.error.detail;
  const auto& r = *outcome.result;
  engine::FieldErrors schema_errors;
  BuiltinKinds().Find("fk_poly")->result_schema().Validate(r, schema_errors);
  for (const auto& e : schema_errors) ADD_FAILURE() << e.path << ": " << e.message;
  ASSERT_EQ(r["fits"].size(), 2u * 4u * 2u * 2u);  // nodes x components x abscissae x orders
  const auto& f = r["fits"][0];
  for (const char* key : {"y", "x", "nodes", "order", "coefficients", "r2", "rmse"})
    EXPECT_TRUE(f.contains(key)) << key;
  EXPECT_TRUE(f["rmse"].contains("uniform_random"));
  EXPECT_TRUE(f["rmse"].contains("chebyshev_random"));
  EXPECT_EQ(r["tables"].size(), 6u);
  EXPECT_EQ(r["chosen"].size(), 4u);
  EXPECT_EQ(r["unit_norm"]["within_tolerance"], true);
}

}  // namespace
}  // namespace cablessail::jobs
