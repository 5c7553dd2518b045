// Sampling sweeps whose axes carry distributions (normal, lognormal, uniform, truncated normal,
// triangular) drawn by Sobol', Saltelli, Latin hypercube or uniform random sampling, their
// validation, and the statistics of a collected column over the children's table.
#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <cmath>

#include "jobs/sweep/sweep.hpp"
#include "jobs/sweep/sweep_statistics.hpp"
#include "tests/support/solar_cruiser_closed_form.hpp"

namespace cablessail::jobs {
namespace {

constexpr double kSc = testing::kScTensionTimesRadiusNm;  // T·r (N·m)

json RadiusMarginSweep(int samples, const std::string& sampling = "sobol") {
  json r = json::parse(R"({"kind": "mission_check",
    "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "max_tension_n": 200},
    "mode": "sample", "seed": 7,
    "axes": [{"path": "/spacecraft/boom/cable_radius_m",
              "distribution": {"type": "normal", "mean": 0.02, "sd": 0.002}},
             {"path": "/margin", "distribution": {"type": "uniform", "min": 1.8, "max": 2.2}}],
    "collect": {"tension_n": "/required_tension_n", "outcome": "/outcome"}})");
  r["samples"] = samples;
  r["sampling"] = sampling;
  return r;
}

PreparedSweep Prepare(const json& request) {
  auto parsed = ParseSweepRequest(request, BuiltinKinds(), SweepLimits{});
  if (auto* p = std::get_if<Problem>(&parsed)) {
    ADD_FAILURE() << p->ToJson().dump(2);
    return {};
  }
  return std::get<PreparedSweep>(parsed);
}

Problem Reject(const json& request, SweepLimits limits = {}) {
  auto parsed = ParseSweepRequest(request, BuiltinKinds(), limits);
  if (auto* p = std::get_if<Problem>(&parsed)) return *p;
  ADD_FAILURE() << "accepted: " << request.dump();
  return {};
}

bool HasError(const Problem& p, const std::string& path) {
  for (const auto& e : p.errors) {
    if (e.path == path) return true;
  }
  return false;
}

TEST(SweepDistributions, SobolAxesFollowTheirDistributions) {
  const auto prepared = Prepare(RadiusMarginSweep(1024));
  ASSERT_EQ(prepared.children.size(), 1024u);
  double sum = 0, sum2 = 0, lo = 1e9, hi = -1e9;
  for (const auto& c : prepared.children) {
    const double r = c.values[0].get<double>(), m = c.values[1].get<double>();
    sum += r;
    sum2 += r * r;
    lo = std::min(lo, m);
    hi = std::max(hi, m);
  }
  const double mean = sum / 1024, sd = std::sqrt(sum2 / 1024 - mean * mean);
  // Sobol' points beat the Monte Carlo error (σ/√n = 6e-5 on the mean) by far.
  EXPECT_NEAR(mean, 0.02, 6e-5);
  EXPECT_NEAR(sd, 0.002, 0.002 / std::sqrt(2.0 * 1024));
  EXPECT_GE(lo, 1.8);
  EXPECT_LE(hi, 2.2);
  EXPECT_LT(lo, 1.801);
  EXPECT_GT(hi, 2.199);
  // relative_sd is sd / |mean|; the stored definition keeps sd.
  json relative = RadiusMarginSweep(16);
  relative["axes"][0]["distribution"] = {{"type", "normal"}, {"mean", 0.02}, {"relative_sd", 0.1}};
  const auto again = Prepare(relative);
  EXPECT_EQ(again.definition.ToJson()["axes"][0]["distribution"]["sd"], 0.002);
  EXPECT_EQ(again.children[5].values, prepared.children[5].values);
}

TEST(SweepDistributions, ExtendingASobolSweepContinuesTheSequence) {
  const auto whole = Prepare(RadiusMarginSweep(64));
  const auto half = Prepare(RadiusMarginSweep(32));
  auto extended = ExtendSweep(SweepDefinition::FromJson(half.definition.ToJson()),
                              {{"samples", 32}}, BuiltinKinds(), SweepLimits{});
  ASSERT_TRUE(std::holds_alternative<PreparedSweep>(extended));
  const auto& fresh = std::get<PreparedSweep>(extended).children;
  ASSERT_EQ(fresh.size(), 32u);
  EXPECT_EQ(fresh[0].index, 32);
  EXPECT_EQ(fresh[0].values, whole.children[32].values);
  EXPECT_EQ(fresh[31].values, whole.children[63].values);
}

TEST(SweepDistributions, SaltelliLaysOutSamplesTimesAxesPlusTwo) {
  const auto prepared = Prepare(RadiusMarginSweep(8, "saltelli"));
  ASSERT_EQ(prepared.children.size(), 8u * 4u);
  EXPECT_EQ(prepared.definition.PointCount(), 32);
  for (int j = 0; j < 8; ++j) {
    const auto &a = prepared.children[j * 4].values, &b = prepared.children[j * 4 + 1].values;
    EXPECT_EQ(prepared.children[j * 4 + 2].values, json::array({b[0], a[1]}));  // AB_1
    EXPECT_EQ(prepared.children[j * 4 + 3].values, json::array({a[0], b[1]}));  // AB_2
  }
  // Over the limit counted in points, not samples.
  EXPECT_TRUE(HasError(Reject(RadiusMarginSweep(300, "saltelli"), SweepLimits{1000}), "/samples"));
}

TEST(SweepDistributions, EveryTypeIsAccepted) {
  json request = RadiusMarginSweep(64, "latin_hypercube");
  for (const json& d : {json::parse(R"({"type": "lognormal", "mean": 0.02, "relative_sd": 0.1})"),
                        json::parse(R"({"type": "truncated_normal", "mean": 0.02, "sd": 0.004,
                                        "min": 0.018, "max": 0.03})"),
                        json::parse(R"({"type": "triangular", "min": 0.015, "mode": 0.02,
                                        "max": 0.03})")}) {
    request["axes"][0]["distribution"] = d;
    const auto prepared = Prepare(request);
    ASSERT_EQ(prepared.children.size(), 64u) << d.dump();
    for (const auto& c : prepared.children) EXPECT_GT(c.values[0].get<double>(), 0.0);
  }
}

TEST(SweepDistributions, BadDistributionsNameTheField) {
  auto with = [](const json& distribution, const std::string& path = "") {
    json r = RadiusMarginSweep(16);
    r["axes"][0]["distribution"] = distribution;
    if (!path.empty()) r["axes"][0]["path"] = path;
    return r;
  };
  EXPECT_TRUE(HasError(Reject(with({{"type", "cauchy"}, {"mean", 1}, {"sd", 1}})),
                       "/axes/0/distribution/type"));
  EXPECT_TRUE(HasError(Reject(with({{"type", "normal"}, {"mean", 0.02}, {"sd", 0}})),
                       "/axes/0/distribution/sd"));
  EXPECT_TRUE(HasError(Reject(with({{"type", "normal"}, {"mean", 0.02}, {"sd", -1}})),
                       "/axes/0/distribution/sd"));
  EXPECT_TRUE(HasError(Reject(with({{"type", "uniform"}, {"min", 0.03}, {"max", 0.03}})),
                       "/axes/0/distribution/max"));
  EXPECT_TRUE(HasError(Reject(with({{"type", "normal"}, {"mean", 0.02}, {"scale", 1}})),
                       "/axes/0/distribution/scale"));
  EXPECT_TRUE(HasError(Reject(with({{"type", "uniform"}, {"min", 0}, {"max", 1}}, "/control")),
                       "/axes/0/distribution"));
  json grid = RadiusMarginSweep(16);
  grid.erase("samples");
  grid.erase("sampling");
  grid.erase("seed");
  grid["mode"] = "grid";
  EXPECT_TRUE(HasError(Reject(grid), "/axes/0/distribution"));
  json sampling = RadiusMarginSweep(16, "halton");
  EXPECT_TRUE(HasError(Reject(sampling), "/sampling"));
  EXPECT_TRUE(HasError(Reject(RadiusMarginSweep(200000)), "/samples"));
}

// A table as the workers would write it (f gives each point's {column: value}), with T = kSc / r
// (the end-to-end test checks the same against the real kind through the server).
std::vector<SweepRow> Rows(const PreparedSweep& p, const std::function<json(const json&)>& f) {
  std::vector<SweepRow> rows;
  for (const auto& c : p.children) {
    SweepRow row;
    row.index = c.index;
    row.point = c.values.dump();
    row.state = JobState::kSucceeded;
    const json by_name = f(c.values);  // {column: value}, stored in the sweep's column order
    json collected = json::array();
    for (const auto& col : p.definition.collect) collected.push_back(by_name.at(col.first));
    row.collected = collected.dump();
    rows.push_back(row);
  }
  return rows;
}

json Statistics(const PreparedSweep& p, const std::vector<SweepRow>& rows,
                const std::map<std::string, std::string>& params) {
  auto q = ParseStatisticsQuery(params, p.definition);
  if (auto* problem = std::get_if<Problem>(&q)) {
    ADD_FAILURE() << problem->ToJson().dump(2);
    return {};
  }
  auto s = SweepStatistics(p.definition, rows, std::get<StatisticsQuery>(q));
  if (auto* problem = std::get_if<Problem>(&s)) {
    ADD_FAILURE() << problem->ToJson().dump(2);
    return {};
  }
  return std::get<json>(s);
}

TEST(SweepStatistics, ExceedanceAndQuantilesOfTension) {
  const auto p = Prepare(RadiusMarginSweep(2000));
  auto rows = Rows(p, [](const json& v) {
    return json{{"tension_n", kSc / v[0].get<double>()}, {"outcome", "pass"}};
  });
  const json s = Statistics(p, rows, {{"column", "tension_n"}, {"above", "95"}});
  const double exact =
      boost::math::cdf(boost::math::normal_distribution<double>(0.02, 0.002), kSc / 95);
  EXPECT_EQ(s["count"], 2000);
  EXPECT_EQ(s["missing"], 0);
  EXPECT_EQ(s["complete"], true);
  EXPECT_NEAR(exact, 0.1837, 1e-4);
  EXPECT_LE(s["exceedance"]["ci95"][0].get<double>(), exact);
  EXPECT_GE(s["exceedance"]["ci95"][1].get<double>(), exact);
  EXPECT_NEAR(s["quantiles"]["0.05"].get<double>(), 74.23, 0.7423);
  EXPECT_NEAR(s["quantiles"]["0.5"].get<double>(), 86.44, 0.8644);
  EXPECT_NEAR(s["quantiles"]["0.95"].get<double>(), 103.46, 1.0346);
  EXPECT_EQ(s["convergence"]["rows"].back()[0], 2000);
  EXPECT_FALSE(s.contains("sobol"));
  // Nulls (an unreachable requirement) count as above and never as below; a running child makes
  // the statistics partial.
  rows[0].collected = json::array({"fail", nullptr}).dump();  // (outcome, tension_n)
  rows[1].state = JobState::kRunning;
  const json partial = Statistics(p, rows, {{"column", "tension_n"}, {"above", "1e6"}});
  EXPECT_EQ(partial["count"], 1999);
  EXPECT_EQ(partial["missing"], 1);
  EXPECT_EQ(partial["complete"], false);
  EXPECT_EQ(partial["exceedance"]["events"], 1);
  const json below = Statistics(p, rows, {{"column", "tension_n"}, {"below", "1e6"}});
  EXPECT_EQ(below["exceedance"]["events"], 1998);
  const json fail = Statistics(p, rows, {{"column", "outcome"}, {"equals", "fail"}});
  EXPECT_EQ(fail["exceedance"]["events"], 1);
  EXPECT_TRUE(fail["mean"].is_null());
}

TEST(SweepStatistics, SobolIndicesOfALinearModel) {
  // f = 2 x1 + x2 with x_i ~ U(0, 1): V = 5/12, S1 = ST1 = 4/5, S2 = ST2 = 1/5.
  json request = RadiusMarginSweep(1024, "saltelli");
  request["axes"][0] = {{"path", "/margin"},
                        {"distribution", {{"type", "uniform"}, {"min", 1}, {"max", 2}}}};
  request["axes"][1] = {{"path", "/eta"},
                        {"distribution", {{"type", "uniform"}, {"min", 0}, {"max", 1}}}};
  const auto p = Prepare(request);
  const auto rows = Rows(p, [](const json& v) {
    return json{{"tension_n", 2 * v[0].get<double>() + v[1].get<double>()}, {"outcome", "pass"}};
  });
  const json s = Statistics(p, rows, {{"column", "tension_n"}});
  EXPECT_EQ(s["sobol_base_samples"], 1024);
  const json& s1 = s["sobol"]["/margin"];
  const json& s2 = s["sobol"]["/eta"];
  for (const auto& [index, truth] : {std::pair{&s1, 0.8}, std::pair{&s2, 0.2}}) {
    for (const char* which : {"first", "total"}) {
      const json& ci = (*index)[std::string(which) + "_ci95"];
      EXPECT_LE(ci[0].get<double>(), truth) << which;
      EXPECT_GE(ci[1].get<double>(), truth) << which;
    }
  }
}

TEST(SweepStatistics, BadQueriesNameTheParameter) {
  const auto p = Prepare(RadiusMarginSweep(64));
  const auto rows = Rows(p, [](const json& v) {
    return json{{"tension_n", kSc / v[0].get<double>()}, {"outcome", "pass"}};
  });
  auto reject = [&](const std::map<std::string, std::string>& params, const std::string& path) {
    auto q = ParseStatisticsQuery(params, p.definition);
    if (auto* problem = std::get_if<Problem>(&q)) return HasError(*problem, path);
    auto s = SweepStatistics(p.definition, rows, std::get<StatisticsQuery>(q));
    if (auto* problem = std::get_if<Problem>(&s)) return HasError(*problem, path);
    return false;
  };
  EXPECT_TRUE(reject({{"column", "stroke_m"}}, "/query/column"));
  EXPECT_TRUE(reject({}, "/query/column"));
  EXPECT_TRUE(reject({{"column", "outcome"}, {"above", "1"}}, "/query/above"));
  EXPECT_TRUE(reject({{"column", "outcome"}, {"below", "1"}}, "/query/below"));
  EXPECT_TRUE(reject({{"column", "tension_n"}, {"above", "x"}}, "/query/above"));
  EXPECT_TRUE(reject({{"column", "tension_n"}, {"sobol", "true"}}, "/query/sobol"));
  EXPECT_TRUE(reject({{"column", "tension_n"}, {"quantiles", "0.5,1.5"}}, "/query/quantiles"));
  EXPECT_TRUE(reject({{"column", "tension_n"}, {"method", "wald"}}, "/query/method"));
  EXPECT_TRUE(reject({{"column", "tension_n"}, {"colum", "x"}}, "/query/colum"));
}

}  // namespace
}  // namespace cablessail::jobs
