#include <gtest/gtest.h>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "tests/support/kind_requests.hpp"

namespace cablessail::jobs {
namespace {

using cablessail::testing::ErrorsOf;

TEST(AssumedModesKind, RejectsBadSpecsWith422) {
  // The NASA TRAC section has no area: the mass per length must be given.
  auto e = ErrorsOf(R"({"kind": "assumed_modes", "spec": {"boom": {"preset": "solar_cruiser"}}})");
  EXPECT_EQ(e.count("/spec/mass_per_length_kg_m"), 1u);
  e = ErrorsOf(R"({"kind": "assumed_modes", "spec": {"boom": {"preset": "polycarbonate_rod_3ft"},
      "modes": 4, "damping": {"model": "modal_ratios", "ratios": [0.1, 0.2]}}})");
  EXPECT_EQ(e["/spec/damping/ratios"], "must have 1 or `modes` (4) values, has 2");
  e = ErrorsOf(R"({"kind": "assumed_modes", "spec": {"boom": {"preset": "polycarbonate_rod_3ft"},
      "damping": {"model": "modal_ratios"}}})");
  EXPECT_EQ(e["/spec/damping/ratios"], "is required for model modal_ratios");
  e = ErrorsOf(R"({"kind": "assumed_modes", "spec": {"boom": {"preset": "polycarbonate_rod_3ft"},
      "modes": 0, "duration_s": -1, "tendon_load": "sideways"}})");
  EXPECT_EQ(e.count("/spec/modes"), 1u);
  EXPECT_EQ(e.count("/spec/duration_s"), 1u);
  EXPECT_EQ(e.count("/spec/tendon_load"), 1u);
}

TEST(AssumedModesKind, RunsWithModalDampingAndComparesWithStatics) {
  auto parsed = ParseJobRequest(json::parse(R"({"kind": "assumed_modes", "spec": {
      "boom": {"preset": "polycarbonate_rod_3ft"}, "modes": 6, "duration_s": 3,
      "damping": {"model": "modal_ratios", "ratios": [0.02]}}})"),
                                BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& request = std::get<JobRequest>(parsed);
  const auto outcome = BuiltinKinds().Find("assumed_modes")->Run(request.spec, {});
  ASSERT_TRUE(outcome.result.has_value()) << outcome.error.detail;
  const auto& r = *outcome.result;
  engine::FieldErrors schema_errors;
  BuiltinKinds().Find("assumed_modes")->result_schema().Validate(r, schema_errors);
  for (const auto& e : schema_errors) ADD_FAILURE() << e.path << ": " << e.message;
  EXPECT_EQ(r["modal_frequencies_rad_s"].size(), 6u);
  EXPECT_EQ(r["envelope"]["valid"], true);
  EXPECT_EQ(r["envelope"]["bounds_every_peak"], true);
  EXPECT_GT(r["envelope"]["c"].get<double>(), 0.0);
  EXPECT_EQ(r["series"]["rows"].size(), 1001u);
  ASSERT_EQ(r["statics_comparison"].size(), 2u);
  // Small deflection: the linear beam and the statics models agree within a few percent.
  for (const auto& s : r["statics_comparison"])
    EXPECT_LT(std::abs(s["relative_difference"].get<double>()), 0.05);
  EXPECT_TRUE(r["thesis_comparison"].is_null());
}

}  // namespace
}  // namespace cablessail::jobs
