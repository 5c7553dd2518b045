// Sampling sweeps with distribution axes and their statistics over HTTP against a real server and
// SQLite file: Solar Cruiser's tension under a normal cable-radius tolerance, where T = 0.02 ·
// 86.43860 / r exactly (attitude, roll none), so P(T > 95 N) and T's quantiles have closed forms;
// the FORM answer of design_search for the same limit state; and 422s naming the field.
#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/http_client.hpp"
#include "tests/support/sc_tolerance_sweep.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/solar_cruiser_closed_form.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using testing::Body;
using testing::Post;
using testing::ServerProcess;

constexpr double kSc = testing::kScTensionTimesRadiusNm;  // T·r, N·m

const json kBase = testing::ScToleranceBase();

json TolerancedSweep(int samples) { return testing::ScToleranceSweep("sobol", samples); }

template <typename Done>
json WaitFor(httplib::Client& c, const std::string& path, Done done, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (;;) {
    auto r = c.Get(path.c_str());
    json body = r && r->status == 200 ? Body(r) : json();
    if (done(body) || std::chrono::steady_clock::now() > until) return body;
    std::this_thread::sleep_for(100ms);
  }
}

bool HasError(const httplib::Result& r, const std::string& path) {
  if (!r || r->status != 422) {
    ADD_FAILURE() << (r ? r->body : "no response");
    return false;
  }
  const json body = Body(r);  // (a range-for over a temporary's member would dangle)
  for (const auto& e : body["errors"]) {
    if (e["path"] == path) return true;
  }
  ADD_FAILURE() << r->body;
  return false;
}

class SweepStatisticsApiTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("statistics.db");
};

TEST_F(SweepStatisticsApiTest, ToleranceStudyMatchesTheClosedFormAndForm) {
  ServerProcess server(db, {"--workers", "2"});
  auto c = server.Client();
  c.set_read_timeout(60, 0);
  auto r = Post(c, "/v1/sweeps", TolerancedSweep(2000));
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = Body(r)["id"];
  // The FORM answer for the same limit state (T ≤ 95 N) runs beside it.
  json form = {{"kind", "design_search"},
               {"spec",
                {{"evaluate", {{{"name", "sc"}, {"kind", "mission_check"}, {"base", kBase}}}},
                 {"variables",
                  {{{"name", "r"},
                    {"path", "/spacecraft/boom/cable_radius_m"},
                    {"distribution", "normal"},
                    {"mean", 0.02},
                    {"sd", 0.002}}}},
                 {"constraints", {{{"result", "/required_tension_n"}, {"max", 95}}}},
                 {"goal", {{"reliability", "form"}}}}}};
  auto job = Post(c, "/v1/jobs", form);
  ASSERT_TRUE(job->status == 202 || job->status == 200) << job->body;
  const std::string job_id = Body(job)["id"];

  // Partial while it runs.
  auto early = c.Get(("/v1/sweeps/" + id + "/statistics?column=tension_n&above=95").c_str());
  ASSERT_EQ(early->status, 200) << early->body;
  const json sweep = WaitFor(
      c, "/v1/sweeps/" + id, [](const json& s) { return s.value("state", "") == "succeeded"; },
      600s);
  ASSERT_EQ(sweep["state"], "succeeded") << sweep.dump();
  auto got =
      c.Get(("/v1/sweeps/" + id + "/statistics?column=tension_n&above=95&quantiles=0.05,0.5,0.95")
                .c_str());
  ASSERT_EQ(got->status, 200) << got->body;
  const json s = Body(got);
  EXPECT_EQ(s["complete"], true);
  EXPECT_EQ(s["count"], 2000);
  EXPECT_EQ(s["missing"], 0);
  const double exact =
      boost::math::cdf(boost::math::normal_distribution<double>(0.02, 0.002), kSc / 95);
  EXPECT_NEAR(exact, 0.1837, 1e-4);
  const json& ci = s["exceedance"]["ci95"];
  EXPECT_LE(ci[0].get<double>(), exact) << s.dump();
  EXPECT_GE(ci[1].get<double>(), exact) << s.dump();
  EXPECT_EQ(s["exceedance"]["method"], "wilson");
  EXPECT_NEAR(s["quantiles"]["0.05"].get<double>(), 74.23, 0.01 * 74.23);
  EXPECT_NEAR(s["quantiles"]["0.5"].get<double>(), 86.44, 0.01 * 86.44);
  EXPECT_NEAR(s["quantiles"]["0.95"].get<double>(), 103.46, 0.01 * 103.46);
  EXPECT_EQ(s["convergence"]["rows"].back()[0], 2000);

  const json done = WaitFor(
      c, "/v1/jobs/" + job_id, [](const json& j) { return j.value("state", "") == "succeeded"; },
      300s);
  ASSERT_EQ(done["state"], "succeeded") << done.dump();
  auto result = c.Get(("/v1/jobs/" + job_id + "/result").c_str());
  ASSERT_EQ(result->status, 200);
  const double pf = Body(result)["probability_of_failure"].get<double>();
  EXPECT_LE(ci[0].get<double>(), pf);
  EXPECT_GE(ci[1].get<double>(), pf);
}

TEST_F(SweepStatisticsApiTest, BadInputIsA422NamingTheFieldOrParameter) {
  ServerProcess server(db, {"--workers", "1", "--max-sweep-points", "5000"});
  auto c = server.Client();
  auto with = [](const json& distribution, const std::string& path = "") {
    json r = TolerancedSweep(16);
    r["axes"][0]["distribution"] = distribution;
    if (!path.empty()) r["axes"][0]["path"] = path;
    return r;
  };
  EXPECT_TRUE(
      HasError(Post(c, "/v1/sweeps", with({{"type", "weibull"}})), "/axes/0/distribution/type"));
  EXPECT_TRUE(HasError(Post(c, "/v1/sweeps", with({{"type", "normal"}, {"mean", 1}, {"sd", 0}})),
                       "/axes/0/distribution/sd"));
  EXPECT_TRUE(HasError(Post(c, "/v1/sweeps", with({{"type", "uniform"}, {"min", 2}, {"max", 1}})),
                       "/axes/0/distribution/max"));
  EXPECT_TRUE(HasError(
      Post(c, "/v1/sweeps", with({{"type", "uniform"}, {"min", 0}, {"max", 1}}, "/roll_method")),
      "/axes/0/distribution"));
  EXPECT_TRUE(HasError(Post(c, "/v1/sweeps", TolerancedSweep(6000)), "/samples"));
  json saltelli = TolerancedSweep(2000);
  saltelli["sampling"] = "saltelli";  // 2000 × (1 + 2) points
  EXPECT_TRUE(HasError(Post(c, "/v1/sweeps", saltelli), "/samples"));

  auto r = Post(c, "/v1/sweeps", TolerancedSweep(8));
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string base = "/v1/sweeps/" + Body(r)["id"].get<std::string>() + "/statistics";
  EXPECT_TRUE(HasError(c.Get((base + "?column=stroke_m").c_str()), "/query/column"));
  EXPECT_TRUE(HasError(c.Get(base.c_str()), "/query/column"));
  EXPECT_TRUE(HasError(c.Get((base + "?column=tension_n&sobol=true").c_str()), "/query/sobol"));
  EXPECT_TRUE(HasError(c.Get((base + "?column=tension_n&above=abc").c_str()), "/query/above"));
  WaitFor(
      c, "/v1/sweeps/" + Body(r)["id"].get<std::string>(),
      [](const json& s) { return s.value("state", "") == "succeeded"; }, 120s);
  EXPECT_TRUE(HasError(c.Get((base + "?column=outcome&above=1").c_str()), "/query/above"));
  const auto outcome = c.Get((base + "?column=outcome&equals=pass").c_str());
  ASSERT_EQ(outcome->status, 200) << outcome->body;
  EXPECT_EQ(Body(outcome)["exceedance"]["trials"], 8);
  const auto missing = c.Get("/v1/sweeps/s_nope/statistics?column=tension_n");
  EXPECT_EQ(missing->status, 404);
}

}  // namespace
}  // namespace cablessail
