// Mission check regimes that were quietly wrong (issue 25): inputs beyond the sail the boom bound
// allows or a sun closer than a point source; a requirement below the model's round-off; a
// curve root claimed finer than the statics resolves it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/sail/mission.hpp"

namespace cablessail::engine::mission {
namespace {

bool HasPath(const FieldErrors& errors, const std::string& path) {
  return std::any_of(errors.begin(), errors.end(),
                     [&](const FieldError& e) { return e.path == path; });
}

MissionCheckSpec WithArea(double area_m2) {
  auto s = SpecForSpacecraft("solar_cruiser");
  s.nominal_sail_area_m2 = area_m2;
  s.boom.length_m = BoomLengthFromArea(area_m2, true);
  return s;
}

TEST(MissionRegimes, SailAreaAndSunDistanceAreBounded) {
  // 1e12 m^2 gave L = 707 km (a boom of 1e9 m is refused), 1e300 printed "nan".
  for (double area : {1e12, 1e300, 2.0000001e8})
    EXPECT_TRUE(HasPath(WithArea(area).Validate(), "/spacecraft/sail_area_m2")) << area;
  EXPECT_FALSE(HasPath(WithArea(2e8).Validate(), "/spacecraft/sail_area_m2"));
  for (double d : {1e-9, 0.0099, 101.0}) {
    auto s = SpecForSpacecraft("solar_cruiser");
    s.srp.distance_au = d;
    EXPECT_TRUE(HasPath(s.Validate(), "/distance_au")) << d;
  }
  auto s = SpecForSpacecraft("solar_cruiser");
  s.srp.distance_au = 0.01;
  EXPECT_TRUE(s.Validate().empty());
}

// The largest sail allowed (L = 10 km) leaves round-off torques of ~1e-10 N m at zero actuation,
// where the torque vanishes by symmetry. A requirement below that is not "0 N, pass", and an
// unreachable verdict never prints a largest torque above the required one as the reason.
TEST(MissionRegimes, RequirementBelowRoundOffIsNotResolved) {
  auto s = WithArea(2e8);
  s.roll_method = RollMethod::kNone;
  s.requirements.name = "custom";
  s.requirements.cases = {{0.0, 0.0, 1e-12, ""}, {35.0, 0.0, 1e-12, ""}};
  const auto r = RunMissionCheck(s);
  ASSERT_FALSE(r.pitch_yaw.empty());
  int round_off_cases = 0;
  for (const auto& c : r.pitch_yaw) {
    const double at_zero = c.curve.rows.front()[1];
    if (at_zero >= c.required_torque_nm) {
      ++round_off_cases;
      EXPECT_FALSE(c.reachable) << c.name;
      EXPECT_EQ(c.verdict.message.rfind("unresolved", 0), 0u) << c.verdict.message;
    }
    if (!c.reachable && c.max_torque_found_nm >= c.required_torque_nm) {
      EXPECT_EQ(c.verdict.message.find("is below the required"), std::string::npos)
          << c.verdict.message;
    }
  }
  EXPECT_GT(round_off_cases, 0) << "no case with a round-off torque at zero above 2e-12 N m";
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.summary.find("not resolved"), std::string::npos) << r.summary;
  EXPECT_EQ(r.summary.find("nan"), std::string::npos) << r.summary;
}

// "Within a tenth of the tolerance" for a root taken on the curve: at 4000 N the statics
// (residual 1e-10) itself resolves the root only to ~4e-7 N, so the curve root was 0.25 of the
// 1e-6 N tolerance from Brent's at 1e-10 while claiming 1e-9. Now it goes to Brent there, and
// every root meets what it claims.
TEST(MissionRegimes, CurveRootsMeetTheirClaimAgainstTheModel) {
  auto spec = SpecForSpacecraft("solar_cruiser");
  spec.nominal_sail_area_m2 = 825.0;
  spec.boom.length_m = BoomLengthFromArea(825.0, false);
  spec.boom.cable_radius_m = 0.0005;
  spec.max_tension_n = 10000.0;
  spec.margin = 3.0;
  spec.roll_method = RollMethod::kTrapezoid;
  const auto fast = RunMissionCheck(spec);
  auto exact_spec = spec;
  exact_spec.root_finding = RootFinding::kBrent;
  exact_spec.tension_tolerance_n = exact_spec.twist_tolerance_deg = 1e-10;
  const auto exact = RunMissionCheck(exact_spec);
  ASSERT_EQ(fast.pitch_yaw.size(), exact.pitch_yaw.size());
  int reachable = 0;
  for (size_t i = 0; i < fast.pitch_yaw.size(); ++i) {
    const auto &a = fast.pitch_yaw[i], &b = exact.pitch_yaw[i];
    ASSERT_EQ(a.reachable, b.reachable) << a.name;
    if (!a.reachable) continue;
    ++reachable;
    const double claim = (a.interpolated ? 0.1 : 1.0) * spec.tension_tolerance_n;
    EXPECT_NEAR(*a.required_tension_n, *b.required_tension_n, claim)
        << a.name << " " << a.verdict.message;
  }
  EXPECT_GT(reachable, 0);
}

}  // namespace
}  // namespace cablessail::engine::mission
