// Boom materials, sections, presets and input validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace cablessail::engine::boom {
namespace {

bool HasPath(const FieldErrors& errors, const std::string& path) {
  for (const auto& e : errors)
    if (e.path == path) return true;
  return false;
}

TEST(BoomPresets, AllValidWithSources) {
  ASSERT_EQ(BoomPresets().size(), 5u);
  for (const auto& p : BoomPresets()) {
    EXPECT_TRUE(p.spec.Validate().empty()) << p.name;
    EXPECT_FALSE(p.source.empty()) << p.name;
    EXPECT_FALSE(p.spec.section.source.empty()) << p.name;
    EXPECT_FALSE(p.spec.material.source.empty()) << p.name;
    EXPECT_EQ(FindBoomPreset(p.name), &p);
  }
  EXPECT_EQ(FindBoomPreset("no_such_boom"), nullptr);
}

TEST(BoomPresets, ThesisValues) {
  const auto* sc = FindBoomPreset("solar_cruiser");
  ASSERT_NE(sc, nullptr);
  EXPECT_DOUBLE_EQ(sc->spec.length_m, 29.0);
  EXPECT_EQ(sc->spec.disk_count, 20);
  EXPECT_DOUBLE_EQ(sc->spec.cable_radius_m, 0.02);
  EXPECT_DOUBLE_EQ(sc->spec.section.i_yy_m4, 491.53865e-12);  // resists 0 deg bending
  EXPECT_DOUBLE_EQ(sc->spec.section.i_xx_m4, 717.57738e-12);
  EXPECT_DOUBLE_EQ(sc->spec.material.youngs_modulus_pa, 173e9);
  EXPECT_DOUBLE_EQ(sc->spec.material.shear_modulus_pa, 5.65e9);
  EXPECT_DOUBLE_EQ(sc->spec.material.density_kg_m3, 1780.0);
  EXPECT_DOUBLE_EQ(FindBoomPreset("solar_polar_imager")->spec.length_m, 59.0);
  const auto* pc = FindBoomPreset("polycarbonate_rod_3ft");
  EXPECT_NEAR(pc->spec.length_m, 0.9144, 1e-12);
  EXPECT_NEAR(pc->spec.cable_radius_m, 0.0127, 1e-12);
  EXPECT_EQ(pc->spec.disk_count, 4);
  const double d = 0.375 * 0.0254;
  EXPECT_NEAR(pc->spec.section.i_yy_m4, M_PI * std::pow(d, 4) / 64.0, 1e-20);
  const auto* tt = FindBoomPreset("tape_trac_2p5m");
  EXPECT_DOUBLE_EQ(tt->spec.cable_radius_m, 14.80893e-3);
  EXPECT_DOUBLE_EQ(tt->spec.section.i_yy_m4, 157.15591e-12);
  EXPECT_DOUBLE_EQ(tt->spec.material.youngs_modulus_pa, 205e9);
  EXPECT_DOUBLE_EQ(FindBoomPreset("tape_trac_1m")->spec.length_m, 1.0);
}

TEST(BoomSections, Formulas) {
  const Section ctm = CtmTubeSection();
  const double I = M_PI * (std::pow(9.85e-3, 4) - std::pow(9.57e-3, 4)) / 64.0;
  EXPECT_NEAR(ctm.i_xx_m4, I, 1e-22);
  EXPECT_NEAR(ctm.j_m4, 2 * I, 1e-22);
  const Section hd = HollowDiskSection(2.0, 1.0);
  EXPECT_NEAR(hd.i_yy_m4, M_PI * 15.0 / 4.0, 1e-12);
  EXPECT_NEAR(hd.area_m2, 3.0 * M_PI, 1e-12);
  const Section ex = ExplicitSection(1, 2, 3, 4);
  EXPECT_EQ(ex.i_xx_m4, 1);
  EXPECT_EQ(ex.i_yy_m4, 2);
  EXPECT_EQ(ex.j_m4, 3);
  EXPECT_EQ(ex.area_m2, 4);
}

TEST(BoomValidation, BadSpecsNameTheField) {
  BoomSpec spec = FindBoomPreset("solar_cruiser")->spec;
  spec.length_m = -3.0;
  spec.disk_count = 0;
  const FieldErrors errors = spec.Validate();
  EXPECT_TRUE(HasPath(errors, "/length_m"));
  EXPECT_TRUE(HasPath(errors, "/disk_count"));
  for (const auto& e : errors) {
    if (e.path == "/length_m") {
      EXPECT_EQ(e.message, "must be > 0");
    }
  }

  BoomSpec bad_section = FindBoomPreset("solar_cruiser")->spec;
  bad_section.section.i_yy_m4 = 0.0;
  bad_section.material.youngs_modulus_pa = std::numeric_limits<double>::quiet_NaN();
  const FieldErrors e2 = bad_section.Validate();
  EXPECT_TRUE(HasPath(e2, "/section/i_yy_m4"));
  EXPECT_TRUE(HasPath(e2, "/material/youngs_modulus_pa"));
}

TEST(BoomValidation, BadLoadsAndSolveVerdict) {
  const BoomSpec spec = FindBoomPreset("solar_cruiser")->spec;
  StaticsLoad load;
  load.tendons.push_back({});
  load.tendons.push_back({});
  load.tendons[0].tension_n = std::numeric_limits<double>::quiet_NaN();
  load.tendons[1].tension_n = -1.0;
  const FieldErrors errors = ValidateStatics(spec, load, StaticsModel::kCcsub, {});
  EXPECT_TRUE(HasPath(errors, "/load/tendons/0/tension_n"));
  EXPECT_TRUE(HasPath(errors, "/load/tendons/1/tension_n"));
  for (auto model :
       {StaticsModel::kCc, StaticsModel::kCcsub, StaticsModel::kCosserat, StaticsModel::kPrb}) {
    const StaticsResult r = SolveStatics(spec, load, model);
    EXPECT_FALSE(r.verdict.converged);
    EXPECT_NE(r.verdict.message.find("/load/tendons/0/tension_n"), std::string::npos);
    EXPECT_TRUE(r.tip.position_m.allFinite());
    EXPECT_TRUE(std::isfinite(r.verdict.residual));
  }
  // Gravity needs a known area (the NASA TRAC area is not in the thesis).
  StaticsLoad g;
  g.gravity_m_s2 = Eigen::Vector3d(-9.81, 0, 0);
  EXPECT_TRUE(
      HasPath(ValidateStatics(spec, g, StaticsModel::kCosserat, {}), "/boom/section/area_m2"));
  // cc takes tendon loads only.
  StaticsLoad f;
  f.tip_force_n = Eigen::Vector3d(1, 0, 0);
  EXPECT_TRUE(HasPath(ValidateStatics(spec, f, StaticsModel::kCc, {}), "/load"));
  StaticsOptions bad;
  bad.prb_joints_per_subsegment = 0;
  EXPECT_TRUE(HasPath(ValidateStatics(spec, {}, StaticsModel::kPrb, bad),
                      "/options/prb_joints_per_subsegment"));
}

TEST(BoomModels, NamesRoundTrip) {
  for (auto model :
       {StaticsModel::kCc, StaticsModel::kCcsub, StaticsModel::kCosserat, StaticsModel::kPrb})
    EXPECT_EQ(ParseModel(ModelName(model)), model);
  EXPECT_FALSE(ParseModel("fem").has_value());
}

}  // namespace
}  // namespace cablessail::engine::boom
