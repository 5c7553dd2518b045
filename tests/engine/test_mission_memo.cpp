// The mission curve memo: runs that differ only in margin or requirements share curves and
// warm-start shapes, and give the same numbers to the last bit as runs without the memo.
#include <gtest/gtest.h>

#include <algorithm>

#include "engine/sail/mission.hpp"

namespace cablessail::engine::mission {
namespace {

void ExpectIdentical(const MissionCheckResult& a, const MissionCheckResult& b) {
  ASSERT_EQ(a.pitch_yaw.size(), b.pitch_yaw.size());
  ASSERT_EQ(a.roll.size(), b.roll.size());
  for (size_t i = 0; i < a.pitch_yaw.size(); ++i) {
    const auto &x = a.pitch_yaw[i], &y = b.pitch_yaw[i];
    EXPECT_EQ(x.reachable, y.reachable);
    EXPECT_EQ(x.required_tension_n, y.required_tension_n) << x.name;  // exact, not near
    EXPECT_EQ(x.cable_displacement_m, y.cable_displacement_m);
    EXPECT_EQ(x.boom_displacement_m, y.boom_displacement_m);
    EXPECT_EQ(x.normal_force_loss_pct, y.normal_force_loss_pct);
    EXPECT_EQ(x.verdict.iterations, y.verdict.iterations);
    EXPECT_EQ(x.verdict.message, y.verdict.message);
    EXPECT_EQ(x.curve.rows.size(), y.curve.rows.size());
    for (size_t k = 0; k < x.curve.rows.size() && k < y.curve.rows.size(); ++k) {
      for (size_t j = 0; j < x.curve.rows[k].size(); ++j) {
        const double u = x.curve.rows[k][j], v = y.curve.rows[k][j];
        EXPECT_TRUE(u == v || (std::isnan(u) && std::isnan(v))) << x.name << " row " << k;
      }
    }
  }
  for (size_t i = 0; i < a.roll.size(); ++i) {
    EXPECT_EQ(a.roll[i].required_twist_deg, b.roll[i].required_twist_deg);
    EXPECT_EQ(a.roll[i].normal_force_loss_pct, b.roll[i].normal_force_loss_pct);
  }
  EXPECT_EQ(a.statics_solves, b.statics_solves);
  EXPECT_EQ(a.summary, b.summary);
}

TEST(MissionMemo, MarginsAndRequirementSetsReuseCurvesBitForBit) {
  MissionMemo memo;
  const std::string key = "solar_cruiser/defaults";
  int n = 0;
  for (const char* set : {"combined", "sbir_2022", "ecf_2022"}) {
    for (double margin : {1.0, 1.5, 2.0, 2.5}) {
      MissionCheckSpec spec = SpecForSpacecraft("solar_cruiser");
      spec.requirements = *NamedRequirements(set, "solar_cruiser");
      spec.margin = margin;
      const auto plain = RunMissionCheck(spec);
      const auto memoised = RunMissionCheck(spec, {}, &memo, key);
      ExpectIdentical(plain, memoised);
      ++n;
    }
  }
  const auto stats = memo.stats();
  EXPECT_EQ(stats.entries, 1u);
  EXPECT_EQ(stats.misses, 1u);
  EXPECT_EQ(stats.hits, static_cast<std::uint64_t>(n - 1));
}

TEST(MissionMemo, UnreachableAndLargestSolvableCasesToo) {
  // Solar Polar Imager with a search limit far past its full-circle limit: the curve stops early
  // and the largest solvable tension is bisected; memoised runs must agree exactly.
  MissionMemo memo;
  for (double margin : {2.0, 4.0, 50.0}) {
    MissionCheckSpec spec = SpecForSpacecraft("solar_polar_imager");
    spec.max_tension_n = 10000.0;
    spec.margin = margin;
    ExpectIdentical(RunMissionCheck(spec), RunMissionCheck(spec, {}, &memo, "spi/10000"));
  }
  EXPECT_EQ(memo.stats().hits, 2u);
}

TEST(MissionMemo, AKeysFirstRunKeepsItsCurvesAndALaterRunThatSolvesItsShapes) {
  // A sweep over the geometry never reads a key's shapes again: its first run keeps the curves
  // (kilobytes), not the 21 bent shapes (~1 MB). A later run that must solve (Brent's root
  // search here) makes them again as the first run did, and keeps them for the runs after it.
  MissionMemo memo;
  MissionCheckSpec spec = SpecForSpacecraft("solar_cruiser");
  spec.root_finding = RootFinding::kBrent;
  std::vector<std::size_t> bytes;
  for (double margin : {1.5, 2.0, 2.5}) {
    spec.margin = margin;
    ExpectIdentical(RunMissionCheck(spec), RunMissionCheck(spec, {}, &memo, "sc/brent"));
    bytes.push_back(memo.stats().bytes);
  }
  EXPECT_LT(bytes[0], std::size_t{64} << 10);
  EXPECT_GT(bytes[1], 10 * bytes[0]);  // the shapes, from the second run on
  EXPECT_EQ(bytes[2], bytes[1]);       // seeded from them: nothing new to keep
  EXPECT_EQ(memo.stats().hits, 2u);
}

TEST(MissionMemo, AHitWhoseCurvesAreKnownSolvesNothingAndCountsAsTheFirstRun) {
  MissionMemo memo;
  MissionCheckSpec spec = SpecForSpacecraft("solar_cruiser");
  const auto first = RunMissionCheck(spec, {}, &memo, "sc/auto");
  spec.margin = 1.5;  // roots on the memoised curves (root_finding auto)
  const auto plain = RunMissionCheck(spec);
  const auto memoised = RunMissionCheck(spec, {}, &memo, "sc/auto");
  ExpectIdentical(plain, memoised);
  EXPECT_EQ(memoised.statics_solves, first.statics_solves);
  EXPECT_LT(memo.stats().bytes, std::size_t{64} << 10);  // it made no shapes to keep
}

TEST(MissionMemo, RollRowsSampledTogetherEqualEachRowAlone) {
  // The twist roll methods sample every row's curve over one sail per twist: each roll case must
  // be the one a check with that row alone gives, to the last bit.
  for (RollMethod method : {RollMethod::kTrapezoid, RollMethod::kSimplified}) {
    MissionCheckSpec spec = SpecForSpacecraft("solar_polar_imager");
    spec.requirements = *NamedRequirements("envelope", "solar_polar_imager");
    spec.roll_method = method;
    ASSERT_GE(spec.requirements.cases.size(), 2u);
    const auto together = RunMissionCheck(spec);
    ASSERT_EQ(together.roll.size(), spec.requirements.cases.size());
    for (const auto& row : spec.requirements.cases) {
      MissionCheckSpec one = spec;
      one.requirements.cases = {row};
      const auto alone = RunMissionCheck(one);
      ASSERT_EQ(alone.roll.size(), 1u);
      const auto it = std::find_if(together.roll.begin(), together.roll.end(),
                                   [&](const RollResult& r) { return r.sia_deg == row.sia_deg; });
      ASSERT_NE(it, together.roll.end());
      const RollResult &a = alone.roll[0], &t = *it;
      EXPECT_EQ(a.required_twist_deg, t.required_twist_deg) << a.name;  // exact, not near
      EXPECT_EQ(a.normal_force_loss_pct, t.normal_force_loss_pct);
      EXPECT_EQ(a.undeformed_normal_force_n, t.undeformed_normal_force_n);
      EXPECT_EQ(a.max_torque_found_nm, t.max_torque_found_nm);
      EXPECT_EQ(a.verdict.message, t.verdict.message);
      EXPECT_EQ(a.curve.rows, t.curve.rows);
    }
  }
}

TEST(MissionMemo, StaysWithinItsByteBound) {
  MissionMemo memo(1);  // smaller than any entry: only the newest stays
  for (double length : {27.0, 28.0, 29.0}) {
    MissionCheckSpec spec = SpecForSpacecraft("solar_cruiser");
    spec.boom.length_m = length;
    std::string key = "L";  // (built in two steps: GCC 12 warns falsely on "L" + to_string)
    key += std::to_string(length);
    RunMissionCheck(spec, {}, &memo, key);
  }
  EXPECT_EQ(memo.stats().entries, 1u);
  EXPECT_EQ(memo.Find("L27.000000"), nullptr);
  EXPECT_NE(memo.Find("L29.000000"), nullptr);
}

}  // namespace
}  // namespace cablessail::engine::mission
