#include <gtest/gtest.h>

#include "jobs/core/canonical.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "tests/support/kind_requests.hpp"

namespace cablessail::jobs {
namespace {

const JobKind& PolyFit() { return *BuiltinKinds().Find("poly_fit"); }

using cablessail::testing::ErrorsOf;

TEST(PolyFitKind, NormalizesDefaultsAndHashes) {
  auto parsed = ParseJobRequest(
      json::parse(
          R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2, 3, 4, 5, 6], "y": {"a": [0, 1, 4, 9, 16, 25, 36]}}})"),
      BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& request = std::get<JobRequest>(parsed);
  EXPECT_EQ(request.spec["orders"], json::parse("[1,2,3,4,5,6]"));
  EXPECT_EQ(request.spec_hash.size(), 64u);
  // The same spec with defaults written out is the same job.
  auto explicit_orders = ParseJobRequest(
      json::parse(
          R"({"kind": "poly_fit", "spec": {"orders": [1,2,3,4,5,6], "x": [0, 1, 2, 3, 4, 5, 6], "y": {"a": [0, 1, 4, 9, 16, 25, 36]}}})"),
      BuiltinKinds());
  EXPECT_EQ(std::get<JobRequest>(explicit_orders).spec_hash, request.spec_hash);
}

TEST(PolyFitKind, RejectsBadSpecsNamingTheField) {
  auto e = ErrorsOf(R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [0, 1]}}})");
  EXPECT_EQ(e["/spec/y/a"], "must have as many values as /x (3), has 2");
  e = ErrorsOf(
      R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [0, 1, 2]}, "orders": [3]}})");
  EXPECT_EQ(e["/spec/orders/0"], "order 3 needs at least 4 distinct x values, /x has 3");
  e = ErrorsOf(
      R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [0, 1, 2]}, "orders": [1, 1]}})");
  EXPECT_EQ(e["/spec/orders/1"], "repeats order 1");
  e = ErrorsOf(R"({"kind": "poly_fit", "spec": {"x": [0, 1, "2"], "y": {"a": [0, 1, 2]}}})");
  EXPECT_EQ(e["/spec/x/2"], "must be of type number, is string");
  e = ErrorsOf(R"({"kind": "poly_fit", "spec": {"x": [0, 1], "y": {}}})");
  EXPECT_EQ(e["/spec/y"], "must have at least 1 members");
  e = ErrorsOf(
      R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [0, 1, 2]}, "orders": [1],
                   "validation": {"x": [0.5], "y": {"b": [1]}}}})");
  EXPECT_EQ(e["/spec/validation/y/a"], "is required: y has a series of that name");
  EXPECT_EQ(e["/spec/validation/y/b"], "has no series of that name in y");
  e = ErrorsOf(R"({"kind": "nope", "spec": {}, "colour": 1})");
  EXPECT_EQ(e["/colour"], "is not a known field");
  EXPECT_NE(e["/kind"].find("poly_fit"), std::string::npos);
  e = ErrorsOf(
      R"({"kind": "poly_fit", "spec": {"x": [0, 1, 2], "y": {"a": [0, 1, 2]}}, "tags": ["ok", "not ok"]})");
  EXPECT_EQ(e.count("/tags/1"), 1u);
}

TEST(PolyFitKind, RunChoosesOrderByValidationRmse) {
  // y = 1 + 2x - x², with a deterministic wiggle; validation on clean data picks order 2.
  json spec = {{"x", json::array()}, {"y", {{"q", json::array()}}}, {"orders", {1, 2, 3, 8}}};
  json vx = json::array(), vy = json::array();
  for (int i = 0; i <= 40; ++i) {
    const double x = i / 10.0;
    spec["x"].push_back(x);
    spec["y"]["q"].push_back(1 + 2 * x - x * x + 0.01 * ((i * 7919) % 13 - 6));
  }
  for (int i = 0; i < 17; ++i) {
    const double x = 0.05 + i * 0.23;
    vx.push_back(x);
    vy.push_back(1 + 2 * x - x * x);
  }
  spec["validation"] = {{"x", vx}, {"y", {{"q", vy}}}};
  engine::FieldErrors errors;
  auto normalized = PolyFit().Normalize(spec, errors);
  ASSERT_TRUE(normalized);
  int calls = 0;
  RunContext context;
  context.progress = [&](double) { return ++calls > 0; };
  const auto outcome = PolyFit().Run(*normalized, context);
  ASSERT_TRUE(outcome.result) << outcome.error.detail;
  const auto& r = *outcome.result;
  EXPECT_EQ(r["best"]["q"], 2);
  EXPECT_EQ(r["fits"].size(), 4u);
  EXPECT_EQ(calls, 4);
  EXPECT_NEAR(r["fits"][1]["coefficients"][2].get<double>(), -1.0, 0.01);
  EXPECT_TRUE(r["fits"][1]["rmse_validation"].is_number());
  EXPECT_EQ(r["spec_hash"], SpecHash("poly_fit", *normalized));
  engine::FieldErrors result_errors;
  PolyFit().result_schema().Validate(r, result_errors);
  EXPECT_TRUE(result_errors.empty()) << result_errors[0].path << " " << result_errors[0].message;
}

TEST(PolyFitKind, BicPicksTheTrueOrderWithoutValidation) {
  json spec = {{"x", json::array()}, {"y", {{"c", json::array()}}}};
  for (int i = 0; i < 50; ++i) {
    const double x = -1 + i / 24.5;
    spec["x"].push_back(x);
    spec["y"]["c"].push_back(x * x * x - 0.5 * x + 1e-3 * (((i * 31) % 7) - 3));
  }
  engine::FieldErrors errors;
  auto normalized = PolyFit().Normalize(spec, errors);
  ASSERT_TRUE(normalized);
  const auto outcome = PolyFit().Run(*normalized, RunContext{});
  ASSERT_TRUE(outcome.result);
  EXPECT_EQ((*outcome.result)["best"]["c"], 3);
  EXPECT_NE((*outcome.result)["best_rule"].get<std::string>().find("BIC"), std::string::npos);
}

TEST(PolyFitKind, StopsWhenProgressSaysSo) {
  json spec = {{"x", {0, 1, 2, 3}}, {"y", {{"a", {0, 1, 2, 3}}}}, {"orders", {1, 2, 3}}};
  engine::FieldErrors errors;
  auto normalized = PolyFit().Normalize(spec, errors);
  RunContext context;
  context.progress = [](double) { return false; };
  const auto outcome = PolyFit().Run(*normalized, context);
  EXPECT_FALSE(outcome.result);
  EXPECT_TRUE(outcome.cancelled);
}

}  // namespace
}  // namespace cablessail::jobs
