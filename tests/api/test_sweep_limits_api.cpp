// What bounds sweeps at submission (issue 27 item 4), against the real server and SQLite file:
// the per-project cap on queued children (429 + Retry-After), the per-sweep work budget and the
// per-point job budget (422 naming the limit), and the token's sweep submission rate (429).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "tests/support/cli_token.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using testing::Body;
using testing::Post;
using testing::ServerProcess;

// `points` poly_fit children (cheap to validate), never linked to earlier identical work.
json FitSweep(int points, double offset = 0) {
  return {{"kind", "poly_fit"},
          {"reuse", "never"},
          {"base", {{"x", {0, 1, 2, 3, 4}}, {"y", {{"a", {1, 3, 5, 7, 9}}}}, {"orders", {1}}}},
          {"axes",
           {{{"path", "/y/a/4"},
             {"range", {{"from", offset}, {"to", offset + 1}, {"points", points}}}}}}};
}

// mission_check children of elements x curve_points sail evaluations each.
json MissionSweep(int points, int elements, int curve_points) {
  json margins = json::array();
  for (int i = 0; i < points; ++i) margins.push_back(1 + 0.001 * i);
  return {{"kind", "mission_check"},
          {"base",
           {{"spacecraft", "solar_cruiser"},
            {"roll_method", "none"},
            {"elements", elements},
            {"curve_points", curve_points}}},
          {"axes", {{{"path", "/margin"}, {"values", margins}}}}};
}

class SweepLimitsTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("limits.db");
};

TEST_F(SweepLimitsTest, QueuedChildrenPerProjectAreCappedWithRetryAfter) {
  ServerProcess server(db, {"--workers", "0", "--max-queued-children", "5000"});
  auto c = server.Client();
  int accepted = 0, refused = 0;
  std::string first_id;
  for (int i = 0; i < 7; ++i) {
    auto r = Post(c, "/v1/sweeps", FitSweep(1000, i));
    ASSERT_TRUE(r);
    if (r->status == 202) {
      ++accepted;
      if (first_id.empty()) first_id = Body(r)["id"];
      continue;
    }
    ASSERT_EQ(r->status, 429) << r->body;
    ++refused;
    EXPECT_EQ(r->get_header_value("Retry-After"), "60");
    EXPECT_NE(Body(r)["detail"].get<std::string>().find("--max-queued-children"),
              std::string::npos);
    EXPECT_EQ(Body(r)["status"], 429);
  }
  EXPECT_EQ(accepted, 5);
  EXPECT_EQ(refused, 2);
  // Nothing of a refused sweep was stored.
  EXPECT_EQ(Body(c.Get("/v1/sweeps?limit=100"))["items"].size(), 5u);
  // Children that leave the queue make room again.
  ASSERT_EQ(Post(c, "/v1/sweeps/" + first_id + "/cancel", json::object())->status, 202);
  EXPECT_EQ(Post(c, "/v1/sweeps", FitSweep(1000, 10))->status, 202);
}

TEST_F(SweepLimitsTest, ASweepsTotalWorkAndEachPointsBudgetAreBounded) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  // 1,000 points each at the per-job budget (100,000 strips x 50 curve points = 5e6): 1,000
  // per-job budgets, over the default --max-sweep-work of 300.
  auto r = Post(c, "/v1/sweeps", MissionSweep(1000, 100000, 50));
  ASSERT_EQ(r->status, 422) << r->body;
  json problem = Body(r);
  ASSERT_EQ(problem["errors"].size(), 1u);
  EXPECT_EQ(problem["errors"][0]["path"], "/axes");
  EXPECT_NE(problem["detail"].get<std::string>().find("--max-sweep-work"), std::string::npos);
  EXPECT_NE(problem["detail"].get<std::string>().find("1000 per-job work budgets"),
            std::string::npos)
      << problem["detail"];
  // One point over the per-job budget is refused as the same job would be.
  r = Post(c, "/v1/sweeps", MissionSweep(2, 100000, 51));
  ASSERT_EQ(r->status, 422) << r->body;
  problem = Body(r);
  EXPECT_NE(problem["errors"][0]["message"].get<std::string>().find("elements × curve_points"),
            std::string::npos)
      << problem.dump();
  // Within both: accepted.
  EXPECT_EQ(Post(c, "/v1/sweeps", MissionSweep(200, 100000, 50))->status, 202);
}

TEST_F(SweepLimitsTest, TheServersMaxSweepWorkGoverns) {
  ServerProcess server(db, {"--workers", "0", "--max-sweep-work", "1"});
  auto c = server.Client();
  auto r = Post(c, "/v1/sweeps", MissionSweep(3, 100000, 25));  // 1.5 budgets
  ASSERT_EQ(r->status, 422) << r->body;
  EXPECT_NE(Body(r)["detail"].get<std::string>().find("must be <= 1 (--max-sweep-work)"),
            std::string::npos);
  EXPECT_EQ(Post(c, "/v1/sweeps", MissionSweep(2, 100000, 25))->status, 202);
}

std::string CreateToken(const std::string& db) {
  return testing::CreateToken(db, "ann", "p1", "writer");
}

TEST_F(SweepLimitsTest, ATokensSweepsHaveASubmissionRateOfTheirOwn) {
  const std::string token = CreateToken(db);
  ASSERT_EQ(token.rfind("cst_", 0), 0u);
  ServerProcess server(db, {"--workers", "0", "--auth", "required", "--sweep-submit-rate-per-s",
                            "0.01", "--sweep-submit-burst", "3"});
  auto c = server.Client();
  const httplib::Headers bearer = {{"Authorization", "Bearer " + token}};
  for (int i = 0; i < 3; ++i) EXPECT_EQ(Post(c, "/v1/sweeps", FitSweep(2, i), bearer)->status, 202);
  auto r = Post(c, "/v1/sweeps", FitSweep(2, 5), bearer);
  ASSERT_EQ(r->status, 429) << r->body;
  EXPECT_GE(std::stoi(r->get_header_value("Retry-After")), 90);
  EXPECT_NE(Body(r)["detail"].get<std::string>().find("--sweep-submit-rate-per-s"),
            std::string::npos);
  // Jobs keep their own bucket.
  EXPECT_EQ(Post(c, "/v1/jobs", testing::kSmallFit, bearer)->status, 202);
}

}  // namespace
}  // namespace cablessail
