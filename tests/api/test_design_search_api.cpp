// design_search through the real server and SQLite file: stored evaluations reused by a search
// run again (same answer, no kind run), progress and cancel of a running search, and
// --max-search-evaluations governing the evaluation budget.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using testing::Body;
using testing::Post;
using testing::ServerProcess;
using testing::WaitFor;

// The smallest passing Solar Cruiser cable radius (docs/design_search.md's first target).
json RadiusSearch(int elements = 580) {
  return {{"kind", "design_search"},
          {"spec",
           {{"evaluate",
             {{{"name", "sc"},
               {"kind", "mission_check"},
               {"base",
                {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", json::object()}}},
                 {"control", "attitude"},
                 {"roll_method", "none"},
                 {"elements", elements}}}}}},
            {"variables",
             {{{"name", "r"},
               {"path", "/spacecraft/boom/cable_radius_m"},
               {"min", 0.005},
               {"max", 0.05}}}},
            {"constraints", {{{"result", "/outcome"}, {"equals", "pass"}}}},
            {"goal", {{"minimize", "r"}}},
            {"tolerance", 2e-5}}}};
}

std::string Submit(httplib::Client& c, const json& body) {
  auto r = Post(c, "/v1/jobs", body);
  EXPECT_TRUE(r && r->status == 202) << (r ? r->body : "no answer");
  return r && r->status == 202 ? Body(r)["id"].get<std::string>() : "";
}

json ResultOf(httplib::Client& c, const std::string& id) {
  const json job = WaitFor(c, id, {"succeeded", "failed", "cancelled"}, 180s);
  EXPECT_EQ(job["state"], "succeeded") << job.dump();
  auto r = c.Get(("/v1/jobs/" + id + "/result").c_str());
  return r && r->status == 200 ? Body(r) : json();
}

class DesignSearchApiTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("search.db");
};

TEST_F(DesignSearchApiTest, ASearchRunAgainReusesStoredEvaluationsWithTheSameAnswer) {
  ServerProcess server(db);
  auto c = server.Client();
  const std::string first_id = Submit(c, RadiusSearch());
  const json first = ResultOf(c, first_id);
  ASSERT_TRUE(first.is_object());
  EXPECT_EQ(first["reused"], 0);
  const int runs = first["runs"];
  ASSERT_GT(runs, 10);
  // Each point it evaluated, stored as a mission_check job of the same project: the search's
  // normalised base (GET /v1/jobs/ID's spec) with the trace's radius set.
  const json base = Body(c.Get(("/v1/jobs/" + first_id).c_str()))["spec"]["evaluate"][0]["base"];
  std::vector<std::string> ids;
  for (const auto& row : first["trace"]["rows"]) {
    json spec = base;
    spec["spacecraft"]["boom"]["cable_radius_m"] = row[1];
    ids.push_back(Submit(c, {{"kind", "mission_check"}, {"spec", spec}}));
  }
  ASSERT_EQ(static_cast<int>(ids.size()), first["evaluations"].get<int>());
  for (const auto& id : ids)
    EXPECT_EQ(WaitFor(c, id, {"succeeded", "failed"}, 60s)["state"], "succeeded");

  const json again = ResultOf(c, Submit(c, RadiusSearch()));
  ASSERT_TRUE(again.is_object());
  EXPECT_EQ(again["reused"], runs);  // every distinct spec came from a stored job
  EXPECT_EQ(again["runs"], 0);
  EXPECT_EQ(again["optimum"], first["optimum"]);
  EXPECT_EQ(again["trace"], first["trace"]);
  EXPECT_EQ(again["outputs"], first["outputs"]);
  EXPECT_EQ(again["evaluations"], first["evaluations"]);
}

TEST_F(DesignSearchApiTest, ARunningSearchReportsProgressAndStopsWhenCancelled) {
  ServerProcess server(db);
  auto c = server.Client();
  // The schema's most sail strips (172x the default): each mission_check run takes long enough
  // (~0.3 s in Release) for the search to be caught running (10x was over in 0.5 s).
  const std::string id = Submit(c, RadiusSearch(100000));
  ASSERT_FALSE(id.empty());
  json job;
  const auto until = std::chrono::steady_clock::now() + 120s;
  for (;;) {
    job = Body(c.Get(("/v1/jobs/" + id).c_str()));
    if (job["state"] != "queued" && job["state"] != "running") break;
    if (job["progress"].get<double>() > 0 && job["phase"] == "searching") break;
    ASSERT_LT(std::chrono::steady_clock::now(), until) << job.dump();
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_EQ(job["state"], "running") << job.dump();
  EXPECT_GT(job["progress"].get<double>(), 0.0);
  EXPECT_LT(job["progress"].get<double>(), 1.0);
  EXPECT_GE(job["live"]["evaluations"].get<int>(), 1);
  auto r = Post(c, "/v1/jobs/" + id + "/cancel", json::object());
  ASSERT_TRUE(r && (r->status == 200 || r->status == 202)) << (r ? r->body : "");
  EXPECT_EQ(WaitFor(c, id, {"cancelled", "succeeded", "failed"}, 60s)["state"], "cancelled");
}

TEST_F(DesignSearchApiTest, TheServersMaxSearchEvaluationsGovernsTheBudget) {
  json big = RadiusSearch();
  big["spec"]["max_evaluations"] = 2500;
  {
    ServerProcess server(db);  // default 2,000
    auto c = server.Client();
    auto r = Post(c, "/v1/jobs", big);
    ASSERT_EQ(r->status, 422) << r->body;
    const json errors = Body(r)["errors"];
    ASSERT_EQ(errors.size(), 1u) << errors.dump();
    EXPECT_EQ(errors[0]["path"], "/spec/max_evaluations");
    EXPECT_NE(errors[0]["message"].get<std::string>().find("--max-search-evaluations"),
              std::string::npos);
    EXPECT_NE(errors[0]["message"].get<std::string>().find("2500 runs"), std::string::npos);
  }
  {
    ServerProcess server(db, {"--max-search-evaluations", "3000", "--workers", "0"});
    auto c = server.Client();
    auto r = Post(c, "/v1/jobs", big);
    EXPECT_EQ(r->status, 202) << r->body;
  }
  {
    ServerProcess server(db, {"--max-search-evaluations", "100", "--workers", "0"});
    auto c = server.Client();
    auto r = Post(c, "/v1/jobs", RadiusSearch());  // the default 500 evaluations
    ASSERT_EQ(r->status, 422) << r->body;
    EXPECT_EQ(Body(r)["errors"][0]["path"], "/spec/max_evaluations");
    json small = RadiusSearch();
    small["spec"]["max_evaluations"] = 100;
    EXPECT_EQ(Post(c, "/v1/jobs", small)->status, 202);
  }
}

}  // namespace
}  // namespace cablessail
