// design_search on mission_check: the issue-23 targets (Solar Cruiser's smallest passing cable
// radius, Solar Polar Imager's shortest boom over length x radius, FORM on the radius, both craft
// at once), 422s naming the field, no feasible point, memo and cancel.
#include <gtest/gtest.h>

#include <cmath>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "tests/support/solar_cruiser_closed_form.hpp"

namespace cablessail::jobs {
namespace {

const JobKind& Kind() { return *BuiltinKinds().Find("design_search"); }
const JobKind& Mission() { return *BuiltinKinds().Find("mission_check"); }

// T ∝ 1/r exactly in ccsub: Solar Cruiser's T·r (attitude, margin 2, roll none), N·m.
constexpr double kScTr = testing::kScTensionTimesRadiusNm;

std::map<std::string, std::string> ErrorsOf(const std::string& spec) {
  auto parsed = ParseJobRequest(json::parse(R"({"kind": "design_search", "spec": )" + spec + "}"),
                                BuiltinKinds());
  std::map<std::string, std::string> out;
  if (auto* p = std::get_if<Problem>(&parsed)) {
    EXPECT_EQ(StoredStatus(p->code), 422);
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}

json RunSpec(const std::string& spec) {
  engine::FieldErrors errors;
  auto n = Kind().Normalize(json::parse(spec), errors);
  EXPECT_TRUE(n) << (errors.empty() ? "" : errors[0].path + " " + errors[0].message);
  if (!n) return nullptr;
  const auto outcome = Kind().Run(*n, RunContext{});
  EXPECT_TRUE(outcome.result) << outcome.error.detail;
  if (!outcome.result) return nullptr;
  engine::FieldErrors result_errors;
  Kind().result_schema().Validate(*outcome.result, result_errors);
  EXPECT_TRUE(result_errors.empty()) << result_errors[0].path << " " << result_errors[0].message;
  return *outcome.result;
}

const char* kSc =
    R"({"name": "sc", "kind": "mission_check", "base": {"spacecraft": {"preset": "solar_cruiser",
        "boom": {}}, "control": "attitude", "roll_method": "none"}})";
const char* kSpi =
    R"({"name": "spi", "kind": "mission_check", "base": {"spacecraft": {"preset":
        "solar_polar_imager", "boom": {}}, "control": "attitude", "roll_method": "none"}})";

std::string RadiusSearch(const std::string& evaluate, const std::string& extra = "") {
  return R"({"evaluate": [)" + evaluate + R"(],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.005,
                   "max": 0.05}],
    "constraints": [{"result": "/outcome", "equals": "pass"}],
    "goal": {"minimize": "r"}, "tolerance": 2e-5)" +
         extra + "}";
}

TEST(DesignSearchKind, RejectsBadInputNamingTheField) {
  const std::string var = R"("variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m",
                                            "min": 0.005, "max": 0.05}])";
  const std::string goal = R"("goal": {"minimize": "r"})";
  auto e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc +
                    R"(], "variables": [{"name": "r", "path": "/spacecraft/preset", "min": 0,
                       "max": 1}], )" +
                    goal + "}");
  EXPECT_EQ(e["/spec/variables/0/path"], "is not a numeric field of mission_check specs");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc +
               R"(], "variables": [{"name": "r", "path": "/no/such", "min": 0, "max": 1}], )" +
               goal + "}");
  EXPECT_EQ(e["/spec/variables/0/path"], "is not a field of mission_check specs");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc +
               R"(], "variables": [{"name": "n", "path": "/elements", "min": 10, "max": 600}], )" +
               R"("goal": {"minimize": "n"}})");
  EXPECT_EQ(e["/spec/variables/0/path"],
            "is an integer field of mission_check specs: set integer: true");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc +
               R"(], "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m",
                  "min": 0.05, "max": 0.05}], )" +
               goal + "}");
  EXPECT_EQ(e["/spec/variables/0/max"], "must be > min");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + "], " + var +
               R"(, "goal": {"minimize": "q"}})");
  EXPECT_NE(e["/spec/goal/minimize"].find("unknown variable 'q'"), std::string::npos);
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + "], " + var +
               R"(, "constraints": [{"of": "spi", "result": "/outcome", "equals": "pass"}], )" +
               goal + "}");
  EXPECT_NE(e["/spec/constraints/0/of"].find("unknown evaluation 'spi'"), std::string::npos);
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + "], " + var +
               R"(, "constraints": [{"result": "/tension", "max": 80}], )" + goal + "}");
  EXPECT_EQ(e["/spec/constraints/0/result"], "is not a field of mission_check results");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + R"(],
      "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m",
                     "distribution": "normal", "mean": 0.02, "sd": 0}],
      "constraints": [{"result": "/required_tension_n", "max": 95}],
      "goal": {"reliability": "form"}})");
  EXPECT_EQ(e["/spec/variables/0/sd"], "must be > 0");
  e = ErrorsOf(R"({"evaluate": [{"name": "x", "kind": "warp_drive"}], )" + var + ", " + goal + "}");
  EXPECT_EQ(e["/spec/evaluate/0/kind"], "unknown kind 'warp_drive'");
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + "], " + var + ", " + goal +
               R"(, "max_evaluations": 5000})");
  EXPECT_EQ(e.count("/spec/max_evaluations"), 1u);
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc + ", " + kSpi + "], " + var + ", " + goal +
               R"(, "max_evaluations": 1500})");
  EXPECT_NE(e["/spec/max_evaluations"].find("3000 runs"), std::string::npos);
  // A path the kind's normalisation overwrites (the rounded Eq 2.3 length) changes nothing.
  e = ErrorsOf(std::string(R"({"evaluate": [)") + kSc +
               R"(], "variables": [{"name": "L", "path": "/spacecraft/boom/length_m", "min": 20,
                  "max": 40}], "goal": {"minimize": "L"}})");
  EXPECT_EQ(e.count("/spec/evaluate/0/base"), 1u);
}

TEST(DesignSearchKind, SolarCruiserSmallestPassingRadius) {
  const json r = RunSpec(RadiusSearch(kSc));
  ASSERT_TRUE(r.is_object());
  const double expected = kScTr / 100;
  const double found = r["optimum"]["r"];
  EXPECT_NEAR(found, expected, 1e-4 * expected);
  EXPECT_LE(r["evaluations"].get<int>(), 30);
  EXPECT_TRUE(r["converged"]);
  EXPECT_TRUE(r["feasible"]);
  EXPECT_EQ(r["method"], "bisection");
  EXPECT_EQ(r["outputs"]["sc"]["/outcome"], "pass");
  EXPECT_EQ(r["binding"], json::array({"sc/outcome = \"pass\""}));
  EXPECT_EQ(r["trace"]["columns"], json::parse(R"(["evaluation", "r", "sc/outcome", "feasible"])"));
  EXPECT_EQ(r["trace"]["rows"].size(), r["evaluations"].get<size_t>());
  EXPECT_LT(r["other_side"]["r"].get<double>(), found);
}

TEST(DesignSearchKind, BrentOnTheTensionMarginNeedsFewerEvaluations) {
  // With the tension as a number (<= 100 N) the flip is found on a continuous margin.
  const json r =
      RunSpec(RadiusSearch(kSc, R"(, "constraints": [{"result": "/outcome", "equals": "pass"},
              {"result": "/required_tension_n", "max": 90}])"));
  ASSERT_TRUE(r.is_object());
  const double expected = kScTr / 90;
  EXPECT_NEAR(r["optimum"]["r"].get<double>(), expected, 1e-4 * expected);
  EXPECT_EQ(r["method"], "brent");
  EXPECT_LE(r["evaluations"].get<int>(), 15);
  const json& b = r["binding"];
  EXPECT_NE(std::find(b.begin(), b.end(), "sc/required_tension_n <= 90"), b.end());
  const double dTdr = r["sensitivity"]["constraints"]["sc/required_tension_n <= 90"]["r"];
  EXPECT_NEAR(dTdr, -90.0 / expected, 0.01 * 90.0 / expected);  // T = c / r
}

double ShortestSpiBoomByBisection(double radius) {
  // Reference: bisection on length at the radius bound, mission_check run directly.
  auto tension = [&](double length) {
    engine::FieldErrors errors;
    json spec = json::parse(
        R"({"spacecraft": {"preset": "solar_polar_imager", "boom": {}}, "boom_length": "given",
            "control": "attitude", "roll_method": "none"})");
    spec["spacecraft"]["boom"]["length_m"] = length;
    spec["spacecraft"]["boom"]["cable_radius_m"] = radius;
    const auto n = Mission().Normalize(spec, errors);
    const auto out = Mission().Run(*n, RunContext{});
    const json t = (*out.result)["required_tension_n"];
    return t.is_number() ? t.get<double>() : 1e9;
  };
  double lo = 30, hi = 80;  // T > 80 at lo, <= 80 at hi
  while (hi - lo > 0.005) {
    const double mid = (lo + hi) / 2;
    (tension(mid) <= 80 ? hi : lo) = mid;
  }
  return hi;
}

TEST(DesignSearchKind, SolarPolarImagerShortestBoomOverLengthAndRadius) {
  const json r = RunSpec(R"({"evaluate": [{"name": "spi", "kind": "mission_check",
      "base": {"spacecraft": {"preset": "solar_polar_imager", "boom": {}}, "boom_length": "given",
               "control": "attitude", "roll_method": "none"}}],
    "variables": [{"name": "L", "path": "/spacecraft/boom/length_m", "min": 30, "max": 80},
                  {"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.01,
                   "max": 0.04}],
    "constraints": [{"result": "/outcome", "equals": "pass"},
                    {"result": "/required_tension_n", "max": 80}],
    "goal": {"minimize": "L"}, "max_evaluations": 150})");
  ASSERT_TRUE(r.is_object());
  const double reference = ShortestSpiBoomByBisection(0.04);
  EXPECT_NEAR(r["optimum"]["L"].get<double>(), reference, 0.02);
  EXPECT_NEAR(r["optimum"]["r"].get<double>(), 0.04, 1e-6);
  EXPECT_LE(r["evaluations"].get<int>(), 150);
  EXPECT_EQ(r["method"], "cobyla");
  const json& b = r["binding"];
  EXPECT_NE(std::find(b.begin(), b.end(), "spi/required_tension_n <= 80"), b.end()) << b;
  EXPECT_NE(std::find(b.begin(), b.end(), "r max"), b.end()) << b;
  EXPECT_NEAR(r["sensitivity"]["objective"]["L"].get<double>(), 1.0, 1e-9);
}

TEST(DesignSearchKind, FormOnTheSolarCruiserRadius) {
  const json r = RunSpec(std::string(R"({"evaluate": [{"name": "sc", "kind": "mission_check",
      "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "control": "attitude",
               "roll_method": "none", "max_tension_n": 200}}],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m",
                   "distribution": "normal", "mean": 0.02, "sd": 0.002}],
    "constraints": [{"result": "/required_tension_n", "max": 95}],
    "goal": {"reliability": "form"}})"));
  ASSERT_TRUE(r.is_object());
  const double beta = (0.02 - kScTr / 95) / 0.002;
  EXPECT_NEAR(r["beta"].get<double>(), beta, 1e-3);
  EXPECT_TRUE(r["converged"]);
  EXPECT_NEAR(r["probability_of_failure"].get<double>(), 0.5 * std::erfc(beta / std::sqrt(2.0)),
              1e-4);
  EXPECT_NEAR(r["design_point"]["r"].get<double>(), kScTr / 95, 1e-6);
  EXPECT_NEAR(r["importance"]["r"].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(r["outputs"]["sc"]["/required_tension_n"].get<double>(), 95.0, 1e-3);
}

TEST(DesignSearchKind, BothCraftAtOnceIsTheLargerOfTheTwo) {
  const json sc = RunSpec(RadiusSearch(kSc));
  const json spi = RunSpec(RadiusSearch(kSpi));
  const json both = RunSpec(RadiusSearch(std::string(kSc) + ", " + kSpi));
  ASSERT_TRUE(sc.is_object() && spi.is_object() && both.is_object());
  const double larger =
      std::max(sc["optimum"]["r"].get<double>(), spi["optimum"]["r"].get<double>());
  EXPECT_NEAR(both["optimum"]["r"].get<double>(), larger, 2e-5 * larger);
  EXPECT_EQ(both["outputs"]["sc"]["/outcome"], "pass");
  EXPECT_EQ(both["outputs"]["spi"]["/outcome"], "pass");
  EXPECT_EQ(both["runs"].get<int>(),
            2 * both["evaluations"].get<int>() - both["memo_hits"].get<int>());
}

TEST(DesignSearchKind, NoFeasiblePointSucceedsWithTheBestPointSeen) {
  const json r = RunSpec(std::string(R"({"evaluate": [)") + kSc + R"(],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.005,
                   "max": 0.01}],
    "constraints": [{"result": "/outcome", "equals": "pass"}], "goal": {"minimize": "r"}})");
  ASSERT_TRUE(r.is_object());
  EXPECT_FALSE(r["converged"]);
  EXPECT_FALSE(r["feasible"]);
  EXPECT_TRUE(r["optimum"]["r"].is_number());
  EXPECT_NE(r["summary"].get<std::string>().find("no feasible point"), std::string::npos);
}

TEST(DesignSearchKind, BoundaryReusesItsEndsAndStopsWhenCancelled) {
  const std::string spec = std::string(R"({"evaluate": [)") + kSc + R"(],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.005,
                   "max": 0.05}],
    "constraints": [{"result": "/outcome", "equals": "pass"}], "goal": {"boundary": "r"},
    "tolerance": 1e-3})";
  const json r = RunSpec(spec);
  ASSERT_TRUE(r.is_object());
  EXPECT_TRUE(r["converged"]);
  EXPECT_GE(r["memo_hits"].get<int>(), 2);  // the two ends, asked for again by the bracket
  EXPECT_NEAR(r["boundary"]["r"].get<double>(), kScTr / 100, 2e-3 * 0.0173);
  engine::FieldErrors errors;
  const auto n = Kind().Normalize(json::parse(spec), errors);
  RunContext context;
  int calls = 0;
  context.progress = [&](double) { return ++calls < 3; };
  const auto outcome = Kind().Run(*n, context);
  EXPECT_TRUE(outcome.cancelled);
  EXPECT_FALSE(outcome.result);
}

}  // namespace
}  // namespace cablessail::jobs
