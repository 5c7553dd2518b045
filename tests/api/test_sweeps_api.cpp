// Sweeps over HTTP against a real server and SQLite file: submit, table (JSON and CSV), children
// as jobs, reuse of identical work, validation before storage, cancel, retry, extend, and a
// kill -9 mid-sweep that loses nothing and runs nothing twice.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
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

json GetSweep(httplib::Client& c, const std::string& id) {
  auto r = c.Get(("/v1/sweeps/" + id).c_str());
  EXPECT_TRUE(r && r->status == 200);
  return Body(r);
}

json WaitForSweep(httplib::Client& c, const std::string& id, std::set<std::string> states,
                  std::chrono::seconds limit = 60s) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (;;) {
    json s = GetSweep(c, id);
    if (states.count(s["state"]) || std::chrono::steady_clock::now() > until) return s;
    std::this_thread::sleep_for(20ms);
  }
}

// poly_fit children: fast, exact (a line through 1, 3, 5, 7, y4 fitted at orders 1..k).
json FitSweep(std::vector<double> last_y, std::vector<int> order) {
  return {{"kind", "poly_fit"},
          {"base", {{"x", {0, 1, 2, 3, 4}}, {"y", {{"a", {1, 3, 5, 7, 9}}}}}},
          {"axes",
           {{{"path", "/y/a/4"}, {"values", last_y}}, {{"path", "/orders/0"}, {"values", order}}}},
          {"collect", {{"r2", "/fits/0/r2"}, {"absent", "/no/such/field"}}},
          {"tags", {"study-1"}}};
}

// Children that each take ~0.3-1 s (prb tension sweeps), to be caught queued and running.
json SlowSweep(int points) {
  json counts = json::array();
  for (int i = 0; i < points; ++i) counts.push_back(40 + i);
  return {{"kind", "tension_sweep"},
          {"base",
           {{"boom", {{"preset", "solar_cruiser"}}},
            {"models", {"prb"}},
            {"tension_n", {{"from", 0}, {"to", 60}, {"points", 40}}}}},
          {"axes", {{{"path", "/tension_n/points"}, {"values", counts}}}},
          {"collect", {{"summary", "/summary"}}}};
}

class SweepApiTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("sweeps.db");
};

TEST_F(SweepApiTest, GridRunsAsJobsAndComesBackAsOneTable) {
  ServerProcess server(db);
  auto c = server.Client();
  auto r = Post(c, "/v1/sweeps", FitSweep({9, 10, 11}, {1, 2}));
  ASSERT_EQ(r->status, 202) << r->body;
  const json sweep = Body(r);
  EXPECT_EQ(r->get_header_value("Location"), "/v1/sweeps/" + sweep["id"].get<std::string>());
  EXPECT_EQ(sweep["points"], 6);
  const std::string id = sweep["id"];
  const json done = WaitForSweep(c, id, {"succeeded", "failed"});
  EXPECT_EQ(done["state"], "succeeded") << done.dump(2);
  EXPECT_EQ(done["counts"]["succeeded"], 6);
  EXPECT_EQ(done["progress"], 1.0);
  EXPECT_EQ(done["eta_s"], 0.0);

  auto t = c.Get(("/v1/sweeps/" + id + "/table").c_str());
  ASSERT_EQ(t->status, 200);
  const json table = Body(t);
  EXPECT_EQ(
      table["columns"],
      json::parse(R"(["index","/y/a/4","/orders/0","absent","r2","state","reason","job_id"])"));
  ASSERT_EQ(table["rows"].size(), 6u);
  // Point 0: y4 = 9 is the exact line, so the order-1 fit has R² = 1; the missing column is null.
  EXPECT_EQ(table["rows"][0][1], 9);
  EXPECT_EQ(table["rows"][0][3], nullptr);
  EXPECT_NEAR(table["rows"][0][4].get<double>(), 1.0, 1e-12);
  EXPECT_LT(table["rows"][4][4].get<double>(), 1.0);  // y4 = 11 is off the line
  EXPECT_EQ(table["rows"][5][5], "succeeded");

  // CSV by Accept and by .csv; one header line and one line per point.
  auto csv = c.Get(("/v1/sweeps/" + id + "/table").c_str(), {{"Accept", "text/csv"}});
  EXPECT_EQ(csv->get_header_value("Content-Type"), "text/csv; charset=utf-8");
  EXPECT_EQ(std::count(csv->body.begin(), csv->body.end(), '\n'), 7);
  EXPECT_EQ(csv->body.rfind("index,/y/a/4,/orders/0,absent,r2,state,reason,job_id\r\n", 0), 0u);
  auto csv2 = c.Get(("/v1/sweeps/" + id + "/table.csv").c_str());
  EXPECT_EQ(csv2->body, csv->body);

  // The children are ordinary jobs that name their sweep and point.
  auto jobs = Body(c.Get(("/v1/jobs?sweep=" + id + "&limit=100").c_str()));
  ASSERT_EQ(jobs["items"].size(), 6u);
  std::set<int> indices;
  for (const auto& j : jobs["items"]) {
    EXPECT_EQ(j["sweep_id"], id);
    indices.insert(j["sweep_index"].get<int>());
  }
  EXPECT_EQ(indices.size(), 6u);
  auto listed = Body(c.Get("/v1/sweeps?tag=study-1"));
  ASSERT_EQ(listed["items"].size(), 1u);
  EXPECT_EQ(listed["items"][0]["id"], id);
  EXPECT_EQ(Body(c.Get("/v1/sweeps?state=running"))["items"].size(), 0u);
  EXPECT_EQ(Body(c.Get("/v1/sweeps?state=succeeded"))["items"].size(), 1u);
}

TEST_F(SweepApiTest, IdenticalPointsReuseSucceededResults) {
  ServerProcess server(db);
  auto c = server.Client();
  const std::string first = Body(Post(c, "/v1/sweeps", FitSweep({9, 10}, {1, 2})))["id"];
  WaitForSweep(c, first, {"succeeded"});
  // The same points spelled differently (2.0 for 2, 9.0 for 9) plus one new point.
  json again = FitSweep({9.0, 10.0, 12.0}, {1, 2});
  again["axes"][1]["values"] = json::parse("[1.0, 2e0]");
  auto r = Post(c, "/v1/sweeps", again);
  ASSERT_EQ(r->status, 202) << r->body;
  const json second = Body(r);
  EXPECT_EQ(second["reused"], 4);
  const json done = WaitForSweep(c, second["id"], {"succeeded"});
  EXPECT_EQ(done["counts"]["succeeded"], 6);
  auto children = Body(c.Get(("/v1/jobs?sweep=" + done["id"].get<std::string>()).c_str()));
  int linked = 0;
  for (const auto& j : children["items"]) {
    if (j["reused_from"].is_null()) continue;
    ++linked;
    const std::string own = j["id"], original = j["reused_from"];
    EXPECT_EQ(c.Get(("/v1/jobs/" + own + "/result").c_str())->body,
              c.Get(("/v1/jobs/" + original + "/result").c_str())->body);
  }
  EXPECT_EQ(linked, 4);
  // reuse: never recomputes everything.
  json fresh = FitSweep({9, 10}, {1, 2});
  fresh["reuse"] = "never";
  EXPECT_EQ(Body(Post(c, "/v1/sweeps", fresh))["reused"], 0);
}

TEST_F(SweepApiTest, ABadPointIsA422AndNothingIsStored) {
  ServerProcess server(db, {"--max-sweep-points", "50"});
  auto c = server.Client();
  auto r = Post(c, "/v1/sweeps", FitSweep({9, 10}, {1, 11}));
  ASSERT_EQ(r->status, 422) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  const json p = Body(r);
  EXPECT_EQ(p["errors"][0]["path"], "/axes/1/values/1") << p.dump(2);
  EXPECT_NE(p["errors"][0]["message"].get<std::string>().find("point 1"), std::string::npos);
  json big = FitSweep({1, 2, 3, 4, 5, 6, 7, 8}, {0, 1, 2, 3, 4, 5, 6});
  r = Post(c, "/v1/sweeps", big);
  ASSERT_EQ(r->status, 422);
  EXPECT_NE(r->body.find("56 points, over this server's limit of 50"), std::string::npos)
      << r->body;
  json unknown = FitSweep({9}, {1});
  unknown["axes"][0]["path"] = "/y/b/0/x";
  r = Post(c, "/v1/sweeps", unknown);
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(Body(c.Get("/v1/sweeps"))["items"].size(), 0u);
  EXPECT_EQ(Body(c.Get("/v1/jobs"))["items"].size(), 0u);
  EXPECT_EQ(c.Get("/v1/sweeps/snope")->status, 404);
  EXPECT_EQ(c.Get("/v1/sweeps/snope/table")->status, 404);
}

TEST_F(SweepApiTest, CancelStopsNewChildrenAndRetryFinishesThem) {
  ServerProcess server(db, {"--workers", "1"});
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/sweeps", SlowSweep(12)))["id"];
  // Wait for the first child to run, then cancel.
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (GetSweep(c, id)["counts"]["running"] == 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(10ms);
  }
  const auto asked = std::chrono::steady_clock::now();
  auto r = c.Post(("/v1/sweeps/" + id + "/cancel").c_str(), "{}", "application/json");
  ASSERT_EQ(r->status, 202) << r->body;
  const json cancelled = WaitForSweep(c, id, {"cancelled"}, 10s);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, 1500ms);
  EXPECT_EQ(cancelled["state"], "cancelled") << cancelled.dump(2);
  EXPECT_EQ(cancelled["counts"]["queued"], 0);
  // A child may finish between our look and the cancel; none may start after it.
  EXPECT_EQ(
      cancelled["counts"]["cancelled"].get<int>() + cancelled["counts"]["succeeded"].get<int>(),
      12);
  EXPECT_GE(cancelled["counts"]["cancelled"], 9);
  // Retry re-queues the failed and cancelled children; the sweep then completes.
  r = c.Post(("/v1/sweeps/" + id + "/retry").c_str(), "{}", "application/json");
  ASSERT_EQ(r->status, 202);
  const json done = WaitForSweep(c, id, {"succeeded", "failed"}, 120s);
  EXPECT_EQ(done["state"], "succeeded") << done.dump(2);
  EXPECT_EQ(done["counts"]["succeeded"], 12);
}

TEST_F(SweepApiTest, ExtendRunsOnlyTheNewPoints) {
  ServerProcess server(db);
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/sweeps", FitSweep({9, 10}, {1})))["id"];
  WaitForSweep(c, id, {"succeeded"});
  const json before = Body(c.Get(("/v1/sweeps/" + id + "/table").c_str()));
  auto r = Post(c, "/v1/sweeps/" + id + "/extend",
                {{"axes", {{{"path", "/orders/0"}, {"values", {2, 3}}}}}});
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(Body(r)["points"], 6);
  WaitForSweep(c, id, {"succeeded"});
  const json after = Body(c.Get(("/v1/sweeps/" + id + "/table").c_str()));
  ASSERT_EQ(after["rows"].size(), 6u);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(after["rows"][i], before["rows"][i]);  // same jobs
  EXPECT_EQ(after["rows"][2][2], 2);
  EXPECT_EQ(Body(c.Get(("/v1/jobs?sweep=" + id).c_str()))["items"].size(), 6u);
  r = Post(c, "/v1/sweeps/" + id + "/extend", {{"samples", 3}});
  EXPECT_EQ(r->status, 422);
}

TEST_F(SweepApiTest, IdempotencyKeyReplaysTheSweep) {
  ServerProcess server(db);
  auto c = server.Client();
  auto a = Post(c, "/v1/sweeps", FitSweep({9}, {1}), {{"Idempotency-Key", "sw-1"}});
  auto b = Post(c, "/v1/sweeps", FitSweep({9}, {1}), {{"Idempotency-Key", "sw-1"}});
  EXPECT_EQ(a->status, 202);
  EXPECT_EQ(b->status, 200);
  EXPECT_EQ(Body(a)["id"], Body(b)["id"]);
  EXPECT_EQ(Post(c, "/v1/sweeps", FitSweep({10}, {1}), {{"Idempotency-Key", "sw-1"}})->status, 422);
}

TEST_F(SweepApiTest, KillNineMidSweepLosesNoChildAndRunsNoneTwice) {
  std::string id;
  {
    ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
    auto c = server.Client();
    id = Body(Post(c, "/v1/sweeps", SlowSweep(10)))["id"];
    const auto until = std::chrono::steady_clock::now() + 60s;
    while (GetSweep(c, id)["counts"]["succeeded"] < 2 && std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(20ms);
    }
    server.Kill();
  }
  ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
  auto c = server.Client();
  const json done = WaitForSweep(c, id, {"succeeded", "failed"}, 120s);
  EXPECT_EQ(done["state"], "succeeded") << done.dump(2);
  EXPECT_EQ(done["counts"]["succeeded"], 10);
  // Exactly one job and one stored result per point.
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(
      raw,
      "SELECT COUNT(*), COUNT(DISTINCT sweep_index), (SELECT COUNT(*) FROM results r "
      "JOIN jobs j ON j.seq = r.job_seq WHERE j.sweep_id = ?1) FROM jobs WHERE "
      "sweep_id = ?1",
      -1, &st, nullptr);
  sqlite3_bind_text(st, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 10);
  EXPECT_EQ(sqlite3_column_int(st, 1), 10);
  EXPECT_EQ(sqlite3_column_int(st, 2), 10);
  sqlite3_finalize(st);
  sqlite3_close(raw);
}

// Group commit (a worker finishes a batch of short children in one transaction): kill -9 twice in
// the middle of an 800-child sweep, each time right after reading which children the API
// reported succeeded. Every child ends with exactly one job row and one result, and none the API
// had acknowledged is lost or run again (its attempt stays what it was at the kill, its collected
// value unchanged). (A child may have run twice before it was acknowledged: with a 1 s lease on a
// slow build a lease can expire mid-run and the job is claimed again; that is not a duplicate.)
TEST_F(SweepApiTest, KillNineDuringGroupCommitsLosesNoAcknowledgedChildAndDuplicatesNone) {
  std::vector<double> last_y;
  for (int i = 0; i < 400; ++i) last_y.push_back(9.0 + 0.01 * i);
  const int points = 800;
  std::string id;
  std::map<std::string, json> acknowledged;    // job id -> its r2, as reported before a kill
  std::map<std::string, int> attempt_at_kill;  // job id -> its attempt once the server was killed
  // The attempts of the sweep's jobs, read from the database file (no server writing it).
  const auto attempts = [&] {
    std::map<std::string, int> out;
    sqlite3* raw = nullptr;
    EXPECT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(raw, "SELECT id, attempt FROM jobs WHERE sweep_id = ?1", -1, &st, nullptr);
    sqlite3_bind_text(st, 1, id.c_str(), -1, SQLITE_TRANSIENT);
    while (sqlite3_step(st) == SQLITE_ROW) {
      out[reinterpret_cast<const char*>(sqlite3_column_text(st, 0))] = sqlite3_column_int(st, 1);
    }
    sqlite3_finalize(st);
    sqlite3_close(raw);
    return out;
  };
  for (const int kill_after : {150, 450}) {
    ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
    auto c = server.Client();
    if (id.empty()) id = Body(Post(c, "/v1/sweeps", FitSweep(last_y, {1, 2})))["id"];
    const auto until = std::chrono::steady_clock::now() + 60s;
    while (GetSweep(c, id)["counts"]["succeeded"] < kill_after &&
           std::chrono::steady_clock::now() < until) {
      std::this_thread::sleep_for(5ms);
    }
    const json table = Body(c.Get(("/v1/sweeps/" + id + "/table").c_str()));
    server.Kill();
    const auto now = attempts();
    for (const auto& row : table["rows"]) {
      if (row[5] != "succeeded") continue;
      const std::string job = row[7].get<std::string>();
      if (!acknowledged.count(job)) attempt_at_kill[job] = now.at(job);
      acknowledged[job] = row[4];
    }
  }
  ASSERT_GE(acknowledged.size(), 450u);
  ASSERT_LT(acknowledged.size(), static_cast<size_t>(points));  // the kills came mid-sweep
  ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
  auto c = server.Client();
  const json done = WaitForSweep(c, id, {"succeeded", "failed"}, 120s);
  EXPECT_EQ(done["state"], "succeeded") << done.dump(2);
  EXPECT_EQ(done["counts"]["succeeded"], points);
  const json table = Body(c.Get(("/v1/sweeps/" + id + "/table").c_str()));
  std::map<std::string, json> r2_now;
  for (const auto& row : table["rows"]) r2_now[row[7].get<std::string>()] = row[4];
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(raw,
                     "SELECT j.id, j.attempt, (SELECT COUNT(*) FROM results r WHERE r.job_seq = "
                     "j.seq) FROM jobs j WHERE j.sweep_id = ?1",
                     -1, &st, nullptr);
  sqlite3_bind_text(st, 1, id.c_str(), -1, SQLITE_TRANSIENT);
  int rows = 0;
  std::set<std::string> ids;
  while (sqlite3_step(st) == SQLITE_ROW) {
    ++rows;
    const std::string job = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    ids.insert(job);
    EXPECT_EQ(sqlite3_column_int(st, 2), 1) << job << ": one stored result per child";
    if (acknowledged.count(job)) {
      EXPECT_EQ(sqlite3_column_int(st, 1), attempt_at_kill.at(job))
          << job << " was acknowledged, then run again";
      EXPECT_EQ(r2_now[job], acknowledged[job]) << job;
    }
  }
  sqlite3_finalize(st);
  sqlite3_close(raw);
  EXPECT_EQ(rows, points);
  EXPECT_EQ(ids.size(), static_cast<size_t>(points));
}

}  // namespace
}  // namespace cablessail
