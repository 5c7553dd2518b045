// Mission check (thesis ch. 2): Tables 2.7-2.10 with the transverse force left out (as the thesis
// evidently did) within 3 % (tensions) and 6 % (twists); with Ft the difference is printed; the
// binding cases the notes name; unreachable targets; requirement sets; validation.
#include <gtest/gtest.h>

#include <cstdio>

#include "engine/boom/boom.hpp"
#include "engine/sail/mission.hpp"

namespace cablessail::engine::mission {
namespace {

MissionCheckSpec Spec(const std::string& craft, bool ft, Control control,
                      RollMethod roll = RollMethod::kTrapezoid, int elements = 580) {
  MissionCheckSpec s = SpecForSpacecraft(craft);
  s.srp.include_transverse_force = ft;
  s.control = control;
  s.roll_method = roll;
  s.elements = elements;
  return s;
}

const PitchYawResult& Binding(const MissionCheckResult& r) {
  return r.pitch_yaw.at(r.binding_pitch_yaw);
}

struct TableRow {
  const char* table;
  const char* craft;
  Control control;
  double tension_n, cable_m, boom_m;
  const char* binding;
};
constexpr TableRow kPitchYaw[] = {
    {"2.7", "solar_cruiser", Control::kAttitude, 84.5198, 0.0123, 8.0087, "sia35_clock90"},
    {"2.7", "solar_polar_imager", Control::kAttitude, 66.6000, 0.0233, 25.0591, "sia35_clock90"},
    {"2.8", "solar_cruiser", Control::kStabilization, 32.4776, 0.0045, 3.1327, "sia0"},
    {"2.8", "solar_polar_imager", Control::kStabilization, 15.8028, 0.0046, 6.3643, "sia0"},
};

TEST(MissionThesis, Tables27And28WithoutTransverseForce) {
  for (const auto& row : kPitchYaw) {
    const auto without = RunMissionCheck(Spec(row.craft, false, row.control, RollMethod::kNone));
    const auto with = RunMissionCheck(Spec(row.craft, true, row.control, RollMethod::kNone));
    ASSERT_TRUE(without.pass) << without.summary;
    ASSERT_TRUE(with.pass) << with.summary;
    const auto& b = Binding(without);
    const auto& bf = Binding(with);
    std::printf(
        "Table %s %-18s binding %-13s thesis %8.4f N %.4f m %.4f m | no Ft %8.4f N (%+5.2f %%) "
        "%.5f m %.4f m | Ft %8.4f N (%+5.2f %%) %.5f m %.4f m\n",
        row.table, row.craft, b.name.c_str(), row.tension_n, row.cable_m, row.boom_m,
        *b.required_tension_n, 100 * (*b.required_tension_n / row.tension_n - 1),
        *b.cable_displacement_m, *b.boom_displacement_m, *bf.required_tension_n,
        100 * (*bf.required_tension_n / row.tension_n - 1), *bf.cable_displacement_m,
        *bf.boom_displacement_m);
    EXPECT_EQ(b.name, row.binding) << row.craft;  // the notes' binding cases
    EXPECT_EQ(bf.name, row.binding) << row.craft;
    EXPECT_NEAR(*b.required_tension_n, row.tension_n, 0.03 * row.tension_n) << row.craft;
    // The displacements at the found tension (the thesis rounds the cable to 0.1 mm).
    EXPECT_NEAR(*b.cable_displacement_m, row.cable_m, 0.03 * row.cable_m + 0.00005) << row.craft;
    EXPECT_NEAR(*b.boom_displacement_m, row.boom_m, 0.03 * row.boom_m) << row.craft;
    // Ft is physics: it opposes the bending torque here, so more tension is needed.
    EXPECT_GT(*bf.required_tension_n, *b.required_tension_n);
    // The inversion is exact: the torque at the found tension is the target.
    EXPECT_TRUE(b.verdict.converged);
  }
}

TEST(MissionThesis, Tables29And210RollWithoutTransverseForce) {
  struct RollRow {
    const char* table;
    const char* craft;
    RollMethod method;
    double twist_deg;
  };
  const RollRow rows[] = {{"2.9", "solar_cruiser", RollMethod::kSimplified, 5.9},
                          {"2.9", "solar_polar_imager", RollMethod::kSimplified, 4.6},
                          {"2.10", "solar_cruiser", RollMethod::kTrapezoid, 5.8},
                          {"2.10", "solar_polar_imager", RollMethod::kTrapezoid, 4.5}};
  for (const auto& row : rows) {
    auto spec = Spec(row.craft, false, Control::kAttitude, row.method);
    const auto without = RunMissionCheck(spec);
    spec.srp.include_transverse_force = true;
    const auto with = RunMissionCheck(spec);
    const auto& b = without.roll.at(without.binding_roll);
    const auto& bf = with.roll.at(with.binding_roll);
    ASSERT_TRUE(b.reachable && bf.reachable);
    std::printf(
        "Table %-4s %-18s %-10s binding %s thesis %.1f deg | no Ft %.3f deg (%+5.2f %%) | Ft "
        "%.3f deg (%+5.2f %%), thrust loss %.4f %%\n",
        row.table, row.craft, std::string(RollMethodName(row.method)).c_str(), b.name.c_str(),
        row.twist_deg, *b.required_twist_deg, 100 * (*b.required_twist_deg / row.twist_deg - 1),
        *bf.required_twist_deg, 100 * (*bf.required_twist_deg / row.twist_deg - 1),
        *bf.normal_force_loss_pct);
    EXPECT_EQ(b.name, "sia35");
    EXPECT_NEAR(*b.required_twist_deg, row.twist_deg, 0.06 * row.twist_deg) << row.craft;
    EXPECT_GT(*bf.required_twist_deg, *b.required_twist_deg);
  }
}

TEST(Mission, ElementCountDoesNotMoveTheAnswer) {
  double t[3];
  const int counts[3] = {58, 580, 5800};
  for (int k = 0; k < 3; ++k) {
    const auto r = RunMissionCheck(
        Spec("solar_cruiser", true, Control::kAttitude, RollMethod::kNone, counts[k]));
    t[k] = *Binding(r).required_tension_n;
  }
  std::printf("required tension: 58 %.6f, 580 %.6f, 5800 %.6f N\n", t[0], t[1], t[2]);
  EXPECT_NEAR(t[0], t[2], 1e-3 * t[2]);
  EXPECT_NEAR(t[1], t[2], 1e-3 * t[2]);
}

TEST(Mission, InversionHitsTheTargetTorque) {
  auto spec = Spec("solar_polar_imager", true, Control::kAttitude, RollMethod::kSimplified);
  const auto r = RunMissionCheck(spec);
  for (const auto& c : r.pitch_yaw) {
    ASSERT_TRUE(c.reachable) << c.name;
    // The curve brackets the answer: the torque crosses the target between two curve rows.
    bool bracketed = false;
    for (size_t i = 1; i < c.curve.rows.size(); ++i)
      bracketed = bracketed || (c.curve.rows[i - 1][1] < c.required_torque_nm &&
                                c.curve.rows[i][1] >= c.required_torque_nm &&
                                c.curve.rows[i - 1][0] <= *c.required_tension_n &&
                                *c.required_tension_n <= c.curve.rows[i][0]);
    EXPECT_TRUE(bracketed) << c.name;
    EXPECT_GT(*c.normal_force_loss_pct, 0.0);
  }
}

// Roots found on the curve's interpolant (root_finding auto) against Brent on the model to a
// tolerance 10^4 times finer: the interpolated ones must be within the tenth of the tolerance they
// claim, and the columns at the root (stroke, deflection, thrust loss) agree to the same order.
TEST(Mission, RootsOnTheCurveMatchBrentOnTheModel) {
  struct Case {
    const char* craft;
    Control control;
    RollMethod roll;
    double max_tension_n;
  };
  int interpolated = 0;
  for (const Case& k :
       {Case{"solar_cruiser", Control::kAttitude, RollMethod::kTrapezoid, 100.0},
        Case{"solar_polar_imager", Control::kAttitude, RollMethod::kSimplified, 100.0},
        Case{"solar_cruiser", Control::kStabilization, RollMethod::kTrapezoid, 100.0},
        // past the full-circle limit: the curve ends at the largest solvable tension
        Case{"solar_polar_imager", Control::kAttitude, RollMethod::kNone, 10000.0}}) {
    auto spec = Spec(k.craft, true, k.control, k.roll);
    spec.max_tension_n = k.max_tension_n;
    spec.margin = 3.0;
    const auto fast = RunMissionCheck(spec);
    auto exact_spec = spec;
    exact_spec.root_finding = RootFinding::kBrent;
    exact_spec.tension_tolerance_n = exact_spec.twist_tolerance_deg = 1e-10;
    const auto exact = RunMissionCheck(exact_spec);
    // Each case's actuation within what it claims, and the columns at the root.
    auto compare = [&](const auto& fast_cases, const auto& exact_cases, auto actuation, double tol,
                       auto columns) {
      ASSERT_EQ(fast_cases.size(), exact_cases.size());
      for (size_t i = 0; i < fast_cases.size(); ++i) {
        const auto &a = fast_cases[i], &b = exact_cases[i];
        ASSERT_EQ(a.reachable, b.reachable) << k.craft << " " << a.name;
        if (!a.reachable) continue;
        interpolated += a.interpolated;
        EXPECT_NEAR(actuation(a), actuation(b), a.interpolated ? 0.1 * tol : tol)
            << k.craft << " " << a.name;
        EXPECT_NEAR(*a.normal_force_n, *b.normal_force_n, 1e-8 * *b.normal_force_n);
        EXPECT_EQ(a.verdict.iterations == 0, a.interpolated) << a.verdict.message;
        columns(a, b);
      }
    };
    compare(
        fast.pitch_yaw, exact.pitch_yaw,
        [](const PitchYawResult& c) { return *c.required_tension_n; }, spec.tension_tolerance_n,
        [](const PitchYawResult& a, const PitchYawResult& b) {
          EXPECT_NEAR(*a.cable_displacement_m, *b.cable_displacement_m,
                      1e-8 * *b.cable_displacement_m);
          EXPECT_NEAR(*a.boom_displacement_m, *b.boom_displacement_m,
                      1e-8 * *b.boom_displacement_m);
        });
    compare(
        fast.roll, exact.roll, [](const RollResult& c) { return *c.required_twist_deg; },
        spec.twist_tolerance_deg, [](const RollResult&, const RollResult&) {});
    EXPECT_LE(fast.statics_solves, exact.statics_solves);
    EXPECT_EQ(fast.pass, exact.pass);
  }
  EXPECT_GE(interpolated, 10) << "most cases are decided on the curve";
}

TEST(Mission, RootFindingFallsBackToBrentWhereTheCurveCannotSay) {
  // Five curve points are too few for the degree-7 polynomial.
  auto coarse = Spec("solar_cruiser", true, Control::kAttitude, RollMethod::kTrapezoid);
  coarse.curve_points = 5;
  for (const auto& c : RunMissionCheck(coarse).pitch_yaw) {
    EXPECT_FALSE(c.interpolated) << c.name;
    EXPECT_GT(c.verdict.iterations, 0) << c.name;
    EXPECT_NE(c.verdict.message.find("converged"), std::string::npos) << c.verdict.message;
  }
  // A tolerance finer than the two polynomials agree: Brent on the model, to that tolerance.
  auto fine = Spec("solar_cruiser", true, Control::kAttitude, RollMethod::kTrapezoid);
  fine.tension_tolerance_n = 1e-12;
  for (const auto& c : RunMissionCheck(fine).pitch_yaw) {
    EXPECT_FALSE(c.interpolated) << c.name << ": " << c.verdict.message;
    EXPECT_TRUE(c.verdict.converged) << c.verdict.message;
  }
  // Asked for: Brent always.
  auto brent = Spec("solar_cruiser", true, Control::kAttitude, RollMethod::kTrapezoid);
  brent.root_finding = RootFinding::kBrent;
  const auto r = RunMissionCheck(brent);
  for (const auto& c : r.pitch_yaw) EXPECT_FALSE(c.interpolated) << c.name;
  for (const auto& c : r.roll) EXPECT_FALSE(c.interpolated) << c.name;
}

TEST(Mission, UnreachableReportsTheLargestTorque) {
  auto spec = Spec("solar_cruiser", true, Control::kAttitude, RollMethod::kTrapezoid);
  spec.max_tension_n = 40.0;
  spec.max_twist_deg = 3.0;
  const auto r = RunMissionCheck(spec);
  EXPECT_FALSE(r.pass);
  const auto& b = Binding(r);
  EXPECT_EQ(b.name, "sia35_clock90");
  EXPECT_FALSE(b.reachable);
  EXPECT_FALSE(b.required_tension_n.has_value());
  EXPECT_GT(b.max_torque_found_nm, 0.0);
  EXPECT_LT(b.max_torque_found_nm, b.required_torque_nm);
  EXPECT_DOUBLE_EQ(b.tension_at_max_torque_n, 40.0);
  EXPECT_NE(b.verdict.message.find("unreachable"), std::string::npos);
  EXPECT_FALSE(b.verdict.converged);
  const auto& roll = r.roll.at(r.binding_roll);
  EXPECT_FALSE(roll.reachable);
  EXPECT_NE(r.summary.find("fail"), std::string::npos);
}

TEST(Mission, RequirementSetsKeepTheirDisagreement) {
  const auto sbir = *NamedRequirements("sbir_2022", "solar_cruiser");
  const auto ecf = *NamedRequirements("ecf_2022", "solar_cruiser");
  const auto combined = *NamedRequirements("combined", "solar_cruiser");
  EXPECT_DOUBLE_EQ(sbir.cases[0].pitch_yaw_torque_nm, 5.5e-4);
  EXPECT_DOUBLE_EQ(ecf.cases[0].pitch_yaw_torque_nm, 5.5e-5);
  for (size_t i = 0; i < combined.cases.size(); ++i) {
    EXPECT_EQ(combined.cases[i].pitch_yaw_torque_nm,
              std::max(sbir.cases[i].pitch_yaw_torque_nm, ecf.cases[i].pitch_yaw_torque_nm));
    EXPECT_EQ(combined.cases[i].roll_torque_nm,
              std::max(sbir.cases[i].roll_torque_nm, ecf.cases[i].roll_torque_nm));
  }
  EXPECT_EQ(NamedRequirements("sbir_2022", "solar_polar_imager")->cases[1].sia_deg, 17.0);
  EXPECT_EQ(NamedRequirements("ecf_2022", "solar_polar_imager")->cases[1].sia_deg, 35.0);
  EXPECT_EQ(NamedRequirements("combined", "solar_polar_imager")->cases[1].sia_deg, 35.0);
  EXPECT_FALSE(NamedRequirements("nasa_1999", "solar_cruiser").has_value());
  EXPECT_FALSE(sbir.source.empty());
  // With SBIR, SPI's inclined cases are at 17 deg.
  auto spec = Spec("solar_polar_imager", true, Control::kAttitude, RollMethod::kNone);
  spec.requirements = *NamedRequirements("sbir_2022", "solar_polar_imager");
  const auto r = RunMissionCheck(spec);
  EXPECT_EQ(r.pitch_yaw.at(1).name, "sia17_clock90");
}

TEST(Mission, BoomLengthFromArea) {
  EXPECT_EQ(BoomLengthFromArea(1650, true), 29.0);
  EXPECT_EQ(BoomLengthFromArea(7000, true), 59.0);
  EXPECT_NEAR(BoomLengthFromArea(1650, false), 28.7228, 1e-4);
  EXPECT_NEAR(BoomLengthFromArea(7000, false), 59.1608, 1e-4);
}

TEST(Mission, ValidationNamesTheField) {
  auto spec = Spec("solar_cruiser", true, Control::kAttitude);
  spec.nominal_sail_area_m2 = -1;
  spec.requirements.cases[1].sia_deg = 90;
  spec.elements = 0;
  spec.srp.film.r = 1.5;
  std::map<std::string, std::string> e;
  for (const auto& err : spec.Validate()) e[err.path] = err.message;
  EXPECT_EQ(e["/spacecraft/sail_area_m2"],
            "must be > 0 and <= 2e8 (2 L^2, Eq 2.3, of the longest boom, 10 km)");
  EXPECT_EQ(e["/requirements/cases/1/sia_deg"], "must be >= 0 and < 90");
  EXPECT_EQ(e.count("/elements"), 1u);
  EXPECT_EQ(e.count("/film/r"), 1u);
  const auto r = RunMissionCheck(spec);
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(r.pitch_yaw.empty());
}

TEST(Mission, CancelsWhenProgressSaysStop) {
  int calls = 0;
  EXPECT_THROW(RunMissionCheck(Spec("solar_cruiser", true, Control::kAttitude),
                               [&](double) { return ++calls < 5; }),
               Cancelled);
  EXPECT_EQ(calls, 5);
}

}  // namespace
}  // namespace cablessail::engine::mission

namespace cablessail::engine::mission {
namespace {

TEST(Mission, TendonRollGivesATensionAndTheTrapezoidTwist) {
  auto spec = Spec("solar_cruiser", true, Control::kStabilization, RollMethod::kTendon);
  spec.roll_helical_turns = 5.0;
  const auto tendon = RunMissionCheck(spec);
  spec.roll_method = RollMethod::kTrapezoid;
  const auto trapezoid = RunMissionCheck(spec);
  const auto& a = tendon.roll.at(tendon.binding_roll);
  const auto& b = trapezoid.roll.at(trapezoid.binding_roll);
  ASSERT_TRUE(a.reachable) << a.verdict.message;
  ASSERT_TRUE(a.required_tension_n.has_value());
  std::printf(
      "tendon roll (5 turns, ccsub, disk-routed): %.3f N for %.4f deg (trapezoid %.4f deg)\n",
      *a.required_tension_n, *a.required_twist_deg, *b.required_twist_deg);
  EXPECT_GT(*a.required_tension_n, 0.0);
  EXPECT_LT(*a.required_tension_n, spec.max_tension_n);
  // Same sail model at the twist the tendon gives: the same required twist.
  EXPECT_NEAR(*a.required_twist_deg, *b.required_twist_deg, 1e-4);
  EXPECT_EQ(a.curve.columns[1], "twist_deg");
}

}  // namespace
}  // namespace cablessail::engine::mission
