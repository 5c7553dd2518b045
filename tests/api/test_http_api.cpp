// The HTTP API against a real running server with a real SQLite file, including restarts,
// kill -9 and concurrent clients.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>
#include <vector>

#include "jobs/core/canonical.hpp"
#include "jobs/store/store.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using testing::Body;
using testing::kSmallFit;
using testing::Post;
using testing::ServerProcess;
using testing::WaitFor;

// A prb sweep long enough (~0.5–1 s) to be caught running.
json LongSweep(int points) {
  return {{"kind", "tension_sweep"},
          {"spec",
           {{"boom", {{"preset", "solar_cruiser"}}},
            {"models", {"prb"}},
            {"tension_n", {{"from", 0}, {"to", 60}, {"points", points}}}}}};
}

class ApiTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("api.db");
};

TEST_F(ApiTest, HeadOnEveryGetAndImmutableResultsWithStrongEtags) {
  ServerProcess server(db);
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
  WaitFor(c, id, {"succeeded"});
  const std::vector<std::string> paths = {
      "/v1/jobs",  "/v1/jobs/" + id,     "/v1/jobs/" + id + "/result",
      "/v1/kinds", "/v1/kinds/poly_fit", "/v1/presets",
      "/healthz",  "/metrics",           "/openapi.json"};
  for (const auto& path : paths) {
    auto get = c.Get(path.c_str());
    auto head = c.Head(path.c_str());
    ASSERT_TRUE(get && head) << path;
    EXPECT_EQ(head->status, get->status) << path;
    EXPECT_TRUE(head->body.empty()) << path;
    EXPECT_EQ(head->get_header_value("Content-Type"), get->get_header_value("Content-Type"));
  }
  auto result = c.Get(("/v1/jobs/" + id + "/result").c_str());
  const std::string etag = result->get_header_value("ETag");
  EXPECT_EQ(etag, "\"" + jobs::Sha256Hex(result->body) + "\"") << "strong: no W/ prefix";
  EXPECT_EQ(result->get_header_value("Cache-Control"), "private, max-age=31536000, immutable");
  auto again = c.Get(("/v1/jobs/" + id + "/result").c_str(), {{"If-None-Match", etag}});
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
}

TEST_F(ApiTest, SubmitPollAndReadTheResult) {
  ServerProcess server(db);
  auto c = server.Client();
  auto r = Post(
      c, "/v1/jobs",
      {{"kind", "poly_fit"}, {"spec", kSmallFit["spec"]}, {"name", "line"}, {"tags", {"demo"}}});
  ASSERT_EQ(r->status, 202);
  const auto job = Body(r);
  EXPECT_EQ(r->get_header_value("Location"), "/v1/jobs/" + job["id"].get<std::string>());
  EXPECT_EQ(job["state"], "queued");
  EXPECT_EQ(job["name"], "line");
  EXPECT_EQ(job["spec"]["orders"], json({1, 2}));
  EXPECT_EQ(job["spec_hash"].get<std::string>().size(), 64u);
  const auto done = WaitFor(c, job["id"], {"succeeded", "failed"});
  ASSERT_EQ(done["state"], "succeeded");
  EXPECT_EQ(done["progress"], 1.0);
  EXPECT_EQ(done["attempt"], 1);
  EXPECT_TRUE(done["error"].is_null());
  auto result = c.Get(("/v1/jobs/" + job["id"].get<std::string>() + "/result").c_str());
  ASSERT_EQ(result->status, 200);
  const auto body = Body(result);
  EXPECT_EQ(body["spec_hash"], job["spec_hash"]);
  EXPECT_EQ(body["best"]["a"], 1);
  EXPECT_NEAR(body["fits"][0]["coefficients"][1].get<double>(), 2.0, 1e-12);
}

TEST_F(ApiTest, EtagAndRetryAfter) {
  ServerProcess server(db, {"--workers", "0"});  // jobs stay queued
  auto c = server.Client();
  const auto job = Body(Post(c, "/v1/jobs", kSmallFit));
  const std::string path = "/v1/jobs/" + job["id"].get<std::string>();
  auto r = c.Get(path.c_str());
  ASSERT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Retry-After"), "1");
  const auto etag = r->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  auto again = c.Get(path.c_str(), {{"If-None-Match", etag}});
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
  auto other = c.Get(path.c_str(), {{"If-None-Match", "\"stale\""}});
  EXPECT_EQ(other->status, 200);
  // Cancelling changes the job, so the old ETag no longer matches.
  ASSERT_EQ(Post(c, path + "/cancel", json::object())->status, 200);
  auto changed = c.Get(path.c_str(), {{"If-None-Match", etag}});
  EXPECT_EQ(changed->status, 200);
  EXPECT_EQ(Body(changed)["state"], "cancelled");
  EXPECT_FALSE(changed->has_header("Retry-After"));
}

TEST_F(ApiTest, EveryErrorStatusIsAProblem) {
  ServerProcess server(db, {"--workers", "0", "--max-body-bytes", "2000"});
  auto c = server.Client();
  const auto expect_problem = [](const httplib::Result& r, int status, const std::string& what) {
    ASSERT_TRUE(r) << what;
    EXPECT_EQ(r->status, status) << what;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << what;
    const auto p = json::parse(r->body);
    EXPECT_EQ(p["status"], status) << what;
    EXPECT_TRUE(p.contains("type") && p.contains("title") && p.contains("detail") &&
                p["errors"].is_array())
        << what;
  };
  expect_problem(c.Post("/v1/jobs", "{not json", "application/json"), 400, "malformed");
  expect_problem(c.Post("/v1/jobs", R"({"x": 1e999})", "application/json"), 400, "overflow");
  expect_problem(c.Get("/v1/jobs/jdoesnotexist"), 404, "unknown job");
  expect_problem(c.Get("/v1/jobs/jdoesnotexist/result"), 404, "unknown job result");
  expect_problem(c.Get("/v2/nothing"), 404, "unknown route");
  expect_problem(c.Get("/v1/kinds/nope"), 404, "unknown kind");
  auto r = c.Delete("/v1/jobs");
  expect_problem(r, 405, "wrong method");
  EXPECT_EQ(r->get_header_value("Allow"), "GET, HEAD, POST");
  expect_problem(c.Post("/v1/jobs", std::string(5000, ' '), "application/json"), 413, "too large");
  expect_problem(c.Post("/v1/jobs", kSmallFit.dump(), "text/plain"), 415, "not JSON");
  r = Post(
      c, "/v1/jobs",
      {{"kind", "poly_fit"}, {"spec", {{"x", {0, 1}}, {"y", {{"a", {1, 2}}}}, {"colour", 1}}}});
  expect_problem(r, 422, "unknown field");
  EXPECT_EQ(Body(r)["errors"][0]["path"], "/spec/colour");
  r = Post(c, "/v1/jobs",
           {{"kind", "boom_statics"},
            {"spec", {{"boom", {{"preset", "solar_cruiser"}, {"length_m", -3}}}}}});
  expect_problem(r, 422, "negative length");
  EXPECT_EQ(Body(r)["errors"][0]["path"], "/spec/boom/length_m");
  EXPECT_EQ(Body(r)["errors"][0]["message"], "must be > 0");
  r = c.Get("/v1/jobs?limit=0&colour=red");
  expect_problem(r, 422, "bad query");
  EXPECT_EQ(Body(r)["errors"].size(), 2u);
  expect_problem(c.Get("/v1/jobs?cursor=garbage!"), 422, "bad cursor");
  const auto job = Body(Post(c, "/v1/jobs", kSmallFit));
  const std::string path = "/v1/jobs/" + job["id"].get<std::string>();
  r = c.Get((path + "/result").c_str());
  expect_problem(r, 409, "result of a queued job");
  EXPECT_NE(Body(r)["detail"].get<std::string>().find("queued"), std::string::npos);
  ASSERT_EQ(Post(c, path + "/cancel", json::object())->status, 200);
  expect_problem(Post(c, path + "/cancel", json::object()), 409, "cancel a finished job");
}

TEST_F(ApiTest, IdempotencyKeyReplaysTheSameJob) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  auto first = Post(c, "/v1/jobs", kSmallFit, {{"Idempotency-Key", "abc-1"}});
  ASSERT_EQ(first->status, 202);
  auto replay = Post(c, "/v1/jobs", kSmallFit, {{"Idempotency-Key", "abc-1"}});
  EXPECT_EQ(replay->status, 200);
  EXPECT_EQ(Body(replay)["id"], Body(first)["id"]);
  json different = kSmallFit;
  different["name"] = "other";
  auto conflict = Post(c, "/v1/jobs", different, {{"Idempotency-Key", "abc-1"}});
  EXPECT_EQ(conflict->status, 422);
  EXPECT_EQ(Body(Post(c, "/v1/jobs", kSmallFit))["state"], "queued") << "no key: a new job";
  EXPECT_EQ(Body(c.Get("/v1/jobs"))["items"].size(), 2u);
}

TEST_F(ApiTest, ListsNewestFirstWithFiltersAndCursor) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) {
    json req = kSmallFit;
    req["tags"] = {i % 2 ? "odd" : "even"};
    ids.push_back(Body(Post(c, "/v1/jobs", req))["id"]);
  }
  std::vector<std::string> seen;
  std::string cursor;
  for (int page = 0; page < 10; ++page) {
    auto r = c.Get(("/v1/jobs?limit=3" + (cursor.empty() ? "" : "&cursor=" + cursor)).c_str());
    ASSERT_EQ(r->status, 200);
    const auto body = Body(r);
    for (const auto& item : body["items"]) seen.push_back(item["id"]);
    if (body["next_cursor"].is_null()) break;
    cursor = body["next_cursor"];
  }
  EXPECT_EQ(seen, std::vector<std::string>(ids.rbegin(), ids.rend()));
  EXPECT_EQ(Body(c.Get("/v1/jobs?tag=odd"))["items"].size(), 3u);
  EXPECT_EQ(Body(c.Get("/v1/jobs?state=queued&kind=poly_fit"))["items"].size(), 7u);
  EXPECT_EQ(Body(c.Get("/v1/jobs?state=succeeded"))["items"].size(), 0u);
}

TEST_F(ApiTest, DiscoveryEndpoints) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  auto health = Body(c.Get("/healthz"));
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["schema_version"], jobs::Store::LatestSchemaVersion());
  const auto kinds = Body(c.Get("/v1/kinds"));
  std::set<std::string> names;
  for (const auto& k : kinds["items"]) names.insert(k["name"]);
  EXPECT_TRUE(names.count("poly_fit") && names.count("boom_statics") &&
              names.count("tension_sweep"));
  const auto kind = Body(c.Get("/v1/kinds/boom_statics"));
  EXPECT_EQ(kind["spec_schema"]["properties"]["boom"]["$ref"], "#/$defs/common.boom");
  EXPECT_TRUE(kind["spec_schema"]["$defs"].contains("common.boom"));
  // The properties in the order the schema file writes them (a parsed object's are sorted).
  EXPECT_EQ(kind["spec_order"], json({"boom", "model", "tendons", "gravity_m_s2", "tip_force_n",
                                      "tip_moment_nm", "options"}));
  const auto presets = Body(c.Get("/v1/presets"));
  ASSERT_TRUE(presets["categories"].contains("boom"));
  EXPECT_EQ(presets["categories"]["boom"][0]["name"], "solar_cruiser");
  EXPECT_FALSE(presets["categories"]["boom"][0]["source"].get<std::string>().empty());
  const auto openapi = Body(c.Get("/openapi.json"));
  EXPECT_EQ(openapi["openapi"], "3.1.0");
  EXPECT_TRUE(openapi["paths"].contains("/v1/jobs/{id}/result"));
  EXPECT_TRUE(openapi["components"]["schemas"].contains("poly_fit_spec"));
  // Every $ref in the document resolves inside it.
  std::function<void(const json&)> check = [&](const json& node) {
    if (node.is_object()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (it.key() == "$ref") {
          const std::string ref = it.value();
          ASSERT_EQ(ref.rfind("#/", 0), 0u) << ref;
          EXPECT_NO_THROW(openapi.at(json::json_pointer(ref.substr(1)))) << ref;
        } else {
          check(it.value());
        }
      }
    } else if (node.is_array()) {
      for (const auto& v : node) check(v);
    }
  };
  check(openapi);
  Post(c, "/v1/jobs", kSmallFit);
  const auto metrics = c.Get("/metrics");
  ASSERT_EQ(metrics->status, 200);
  EXPECT_NE(metrics->body.find("cablessail_jobs{state=\"queued\"} 1"), std::string::npos);
  EXPECT_NE(metrics->body.find("cablessail_queue_depth 1"), std::string::npos);
  EXPECT_NE(
      metrics->body.find(
          "cablessail_http_requests_total{route=\"/v1/jobs\",method=\"POST\",status=\"202\"} 1"),
      std::string::npos);
}

TEST_F(ApiTest, CancelARunningJobOverHttp) {
  ServerProcess server(db, {"--workers", "1"});
  auto c = server.Client();
  const auto job = Body(Post(c, "/v1/jobs", LongSweep(30000)));
  const std::string id = job["id"];
  ASSERT_EQ(WaitFor(c, id, {"running", "succeeded", "failed"})["state"], "running");
  const auto asked = std::chrono::steady_clock::now();
  auto r = Post(c, "/v1/jobs/" + id + "/cancel", json::object());
  ASSERT_EQ(r->status, 202);
  EXPECT_TRUE(Body(r)["cancel_requested"].get<bool>());
  EXPECT_EQ(WaitFor(c, id, {"cancelled", "succeeded", "failed"})["state"], "cancelled");
  EXPECT_LT(std::chrono::steady_clock::now() - asked, 1s);
}

TEST_F(ApiTest, RestartKeepsJobsAndRunsWhatWasQueued) {
  std::string queued_id, done_id;
  {
    ServerProcess server(db, {"--workers", "1"});
    auto c = server.Client();
    done_id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
    ASSERT_EQ(WaitFor(c, done_id, {"succeeded"})["state"], "succeeded");
    EXPECT_EQ(server.Stop(), 0) << "SIGTERM is a clean exit";
  }
  {
    ServerProcess server(db, {"--workers", "0"});
    auto c = server.Client();
    queued_id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
    EXPECT_EQ(server.Stop(), 0);
  }
  ServerProcess server(db, {"--workers", "1"});
  auto c = server.Client();
  EXPECT_EQ(Body(c.Get(("/v1/jobs/" + done_id + "/result").c_str()))["best"]["a"], 1);
  EXPECT_EQ(WaitFor(c, queued_id, {"succeeded"})["state"], "succeeded");
}

// Jobs in the store by state, read directly from the SQLite file (as an operator would).
std::map<std::string, std::set<std::string>> JobsByState(const std::string& db) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_busy_timeout(h, 5000);
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(h, "SELECT state, id FROM jobs", -1, &s, nullptr);
  std::map<std::string, std::set<std::string>> out;
  while (sqlite3_step(s) == SQLITE_ROW) {
    out[reinterpret_cast<const char*>(sqlite3_column_text(s, 0))].insert(
        reinterpret_cast<const char*>(sqlite3_column_text(s, 1)));
  }
  sqlite3_finalize(s);
  sqlite3_close(h);
  return out;
}

json WithoutWallTime(json result) {
  result.erase("wall_time_s");
  return result;
}

TEST_F(ApiTest, KillNineMidRunLosesNothingAndRunsEachJobOnce) {
  const int kJobs = 12;
  std::vector<std::string> ids;
  std::set<std::string> running_at_kill;
  {
    ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
    auto c = server.Client();
    for (int i = 0; i < kJobs; ++i) {
      json req = LongSweep((1500 + 10 * i) / testing::kWorkDivisor);  // distinct, ~0.2 s each
      ids.push_back(Body(Post(c, "/v1/jobs", req))["id"]);
    }
    // Freeze the server while jobs run, note which are running, then kill it.
    for (int attempt = 0; attempt < 200 && running_at_kill.empty(); ++attempt) {
      std::this_thread::sleep_for(20ms);
      kill(server.pid(), SIGSTOP);
      running_at_kill = JobsByState(db)["running"];
      if (running_at_kill.empty()) kill(server.pid(), SIGCONT);
    }
    ASSERT_FALSE(running_at_kill.empty());
    server.Kill();
  }
  const auto before = JobsByState(db);
  EXPECT_EQ(before.at("running"), running_at_kill);
  ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
  auto c = server.Client();
  for (const auto& id : ids) {
    const auto job = WaitFor(c, id, {"succeeded", "failed", "cancelled"});
    ASSERT_EQ(job["state"], "succeeded") << id;
    EXPECT_EQ(job["attempt"], running_at_kill.count(id) ? 2 : 1) << id;
  }
  const auto after = JobsByState(db);
  EXPECT_EQ(after.at("succeeded").size(), static_cast<size_t>(kJobs));
  EXPECT_EQ(after.size(), 1u) << "nothing else in any other state";
  // Results equal an uninterrupted in-process run (`cablessail run`).
  const std::string id = *running_at_kill.begin();
  const auto job = WaitFor(c, id, {"succeeded"});
  const std::string request_file = dir.File("req.json");
  {
    FILE* f = fopen(request_file.c_str(), "w");
    const std::string text = json{{"kind", job["kind"]}, {"spec", job["spec"]}}.dump();
    fwrite(text.data(), 1, text.size(), f);
    fclose(f);
  }
  std::string out;
  FILE* p = popen((std::string(CABLESSAIL_BINARY) + " run " + request_file).c_str(), "r");
  char buf[65536];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ASSERT_EQ(pclose(p), 0);
  const auto served = Body(c.Get(("/v1/jobs/" + id + "/result").c_str()));
  EXPECT_EQ(WithoutWallTime(served), WithoutWallTime(json::parse(out)));
}

TEST_F(ApiTest, EightClientsTimesTwoHundredSubmissionsAreStoredOnce) {
  ServerProcess server(db, {"--workers", "1"});
  std::vector<std::thread> clients;
  std::mutex mutex;
  std::set<std::string> ids;
  std::atomic<int> accepted{0}, failures{0};
  for (int t = 0; t < 8; ++t) {
    clients.emplace_back([&, t] {
      auto c = server.Client();
      for (int i = 0; i < 200; ++i) {
        json req = kSmallFit;
        req["name"] = "client" + std::to_string(t) + "-" + std::to_string(i);
        const std::string key = "k-" + std::to_string(t) + "-" + std::to_string(i);
        auto r = Post(c, "/v1/jobs", req, {{"Idempotency-Key", key}});
        if (i % 50 == 0) r = Post(c, "/v1/jobs", req, {{"Idempotency-Key", key}});  // a retry
        if (!r || (r->status != 202 && r->status != 200)) {
          ++failures;
          continue;
        }
        ++accepted;
        std::lock_guard lock(mutex);
        ids.insert(Body(r)["id"].get<std::string>());
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(accepted, 1600);
  EXPECT_EQ(ids.size(), 1600u);
  size_t stored = 0;
  for (const auto& [state, set] : JobsByState(db)) stored += set.size();
  EXPECT_EQ(stored, 1600u);
}

TEST_F(ApiTest, EveryKindRunsOverHttp) {
  ServerProcess server(db, {"--workers", "2"});
  auto c = server.Client();
  const json sc = {{"preset", "solar_cruiser"}};
  const std::vector<json> requests = {
      kSmallFit,
      {{"kind", "boom_statics"}, {"spec", {{"boom", sc}, {"tendons", {{{"tension_n", 30}}}}}}},
      {{"kind", "tension_sweep"},
       {"spec", {{"boom", sc}, {"tension_n", {{"from", 0}, {"to", 85}, {"points", 41}}}}}},
      {{"kind", "mission_check"}, {"spec", {{"spacecraft", "solar_cruiser"}, {"elements", 58}}}},
      {{"kind", "motor_run"}, {"spec", {{"duration_s", 2}}}},
      {{"kind", "fk_poly"}, {"spec", {{"boom", sc}, {"validation_points", 50}}}},
      {{"kind", "assumed_modes"},
       {"spec", {{"boom", {{"preset", "polycarbonate_rod_3ft"}}}, {"duration_s", 2}}}},
      {{"kind", "nn_fk"},
       {"spec",
        {{"boom", sc},
         {"model", "ccsub"},
         {"samples", 400},
         {"layers", 1},
         {"nodes", 8},
         {"epochs", 2},
         {"optimizer", "adam"},
         {"seed", 3}}}},
      {{"kind", "prototype_compare"}, {"spec", {{"prototype", "polycarbonate_rod_3ft"}}}},
  };
  std::vector<std::pair<std::string, std::string>> ids;
  for (const auto& r : requests) {
    auto posted = Post(c, "/v1/jobs", r);
    ASSERT_EQ(posted->status, 202) << r["kind"] << ": " << posted->body;
    ids.emplace_back(r["kind"], Body(posted)["id"]);
  }
  for (const auto& [kind, id] : ids) {
    const auto job = WaitFor(c, id, {"succeeded", "failed", "cancelled"});
    EXPECT_EQ(job["state"], "succeeded") << kind << ": " << job["error"].dump();
    const auto result = Body(c.Get(("/v1/jobs/" + id + "/result").c_str()));
    EXPECT_FALSE(result.value("summary", "").empty()) << kind;
    EXPECT_EQ(result["spec_hash"], job["spec_hash"]) << kind;
  }
}

TEST_F(ApiTest, CliRunExitCodes) {
  const auto run = [&](const std::string& request, std::string* out = nullptr) {
    const std::string file = dir.File("cli.json");
    FILE* f = fopen(file.c_str(), "w");
    fwrite(request.data(), 1, request.size(), f);
    fclose(f);
    FILE* p =
        popen((std::string(CABLESSAIL_BINARY) + " run " + file + " 2>/dev/null").c_str(), "r");
    char buf[4096];
    size_t n;
    std::string text;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) text.append(buf, n);
    if (out) *out = text;
    return WEXITSTATUS(pclose(p));
  };
  std::string out;
  EXPECT_EQ(run(kSmallFit.dump(), &out), 0);
  EXPECT_EQ(json::parse(out)["best"]["a"], 1);
  EXPECT_EQ(run(R"({"kind": "poly_fit", "spec": {"x": [1]}})"), 2);
  EXPECT_EQ(run("not json"), 2);
  // A boom that would curl through itself: the job runs and fails (did_not_converge).
  EXPECT_EQ(
      run(R"({"kind": "boom_statics", "spec": {"boom": {"preset": "solar_cruiser"}, "model": "cc",
                    "tendons": [{"tension_n": 5000}]}})"),
      1);
}

}  // namespace
}  // namespace cablessail
