// The team server over HTTP against the real binary and SQLite file: tokens and roles on every
// endpoint, project isolation, SQL-injection strings in every filter, search, PATCH with If-Match,
// compare, CSV and request export, rate limits, TLS, purge, and no token in logs or the database.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using testing::ServerProcess;

struct Cli {
  int status;
  std::string out;
};

// Runs the binary with `args` (shell words, already quoted) and captures stdout.
Cli RunCli(const std::string& args, bool with_stderr = false) {
  const std::string cmd =
      std::string(CABLESSAIL_BINARY) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string UrlEncode(const std::string& s) {
  std::string out;
  for (unsigned char ch : s) {
    if (std::isalnum(ch) || ch == '-' || ch == '_' || ch == '.' || ch == '/') {
      out.push_back(static_cast<char>(ch));
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", ch);
      out += buf;
    }
  }
  return out;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

json Fit(const std::string& name, std::vector<std::string> tags, double slope = 2) {
  std::vector<double> y;
  for (int i = 0; i < 5; ++i) y.push_back(1 + slope * i);
  return {{"kind", "poly_fit"},
          {"name", name},
          {"tags", tags},
          {"spec", {{"x", {0, 1, 2, 3, 4}}, {"y", {{"a", y}}}, {"orders", {1, 2}}}}};
}

class TeamTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("team.db");
  std::map<std::string, std::string> tokens;  // label → secret

  std::string Token(const std::string& user, const std::string& project, const std::string& role) {
    const auto cli = RunCli("token create --db " + db + " --user " + user + " --project " +
                            project + " --role " + role);
    EXPECT_EQ(cli.status, 0);
    std::string secret = cli.out.substr(0, cli.out.find('\n'));
    EXPECT_EQ(secret.rfind("cst_", 0), 0u);
    return secret;
  }
  static httplib::Headers Bearer(const std::string& t) {
    return t.empty() ? httplib::Headers{} : httplib::Headers{{"Authorization", "Bearer " + t}};
  }
  static json Wait(httplib::Client& c, const std::string& token, const std::string& id) {
    for (int i = 0; i < 3000; ++i) {
      auto r = c.Get(("/v1/jobs/" + id).c_str(), Bearer(token));
      if (r && r->status == 200) {
        auto j = json::parse(r->body);
        if (j["state"] != "queued" && j["state"] != "running") return j;
      }
      std::this_thread::sleep_for(10ms);
    }
    return nullptr;
  }
  static std::string Submit(httplib::Client& c, const std::string& token, const json& body) {
    auto r = c.Post("/v1/jobs", Bearer(token), body.dump(), "application/json");
    EXPECT_TRUE(r && r->status == 202) << (r ? r->body : "no response");
    return r && r->status == 202 ? json::parse(r->body)["id"].get<std::string>() : "";
  }
};

// One request by method, path and optional JSON body, with a token; returns the status.
int Call(httplib::Client& c, const std::string& method, const std::string& path,
         const std::string& token, const std::string& body = "") {
  const auto h =
      token.empty() ? httplib::Headers{} : httplib::Headers{{"Authorization", "Bearer " + token}};
  httplib::Result r = method == "GET"     ? c.Get(path.c_str(), h)
                      : method == "PATCH" ? c.Patch(path.c_str(), h, body, "application/json")
                                          : c.Post(path.c_str(), h, body, "application/json");
  return r ? r->status : -1;
}

TEST_F(TeamTest, EveryEndpointAgainstEveryKindOfCaller) {
  const std::string reader = Token("rita", "p1", "reader"), writer = Token("walt", "p1", "writer"),
                    admin = Token("ada", "p1", "admin"), other = Token("otto", "p2", "admin"),
                    revoked = Token("rex", "p1", "admin");
  const auto list = RunCli("token list --db " + db);
  const auto at = list.out.find("rex");
  const auto line_start = list.out.rfind('\n', at) + 1;
  const std::string revoked_id =
      list.out.substr(line_start, list.out.find(' ', line_start) - line_start);
  ASSERT_EQ(RunCli("token revoke --db " + db + " " + revoked_id).status, 0);
  EXPECT_NE(RunCli("token list --db " + db).out.find("rex"), std::string::npos);

  ServerProcess server(db, {"--auth", "required", "--auth-cache-s", "0"});
  auto c = server.Client();
  const std::string job = Submit(c, writer, Fit("walt's line", {"t"}));
  const std::string job2 = Submit(c, admin, Fit("ada's line", {}));
  ASSERT_EQ(Wait(c, writer, job)["state"], "succeeded");
  ASSERT_EQ(Wait(c, admin, job2)["state"], "succeeded");
  const std::string fit = Fit("x", {}).dump();

  // Columns: none, bad, revoked, reader, writer, admin, other project (an admin there).
  const std::vector<std::string> callers = {"",   "cst_not-a-token", revoked, reader, writer, admin,
                                            other};
  struct Row {
    std::string method, path, body;
    std::array<int, 7> expect;
  };
  const std::vector<Row> rows = {
      {"GET", "/healthz", "", {200, 200, 200, 200, 200, 200, 200}},
      {"GET", "/openapi.json", "", {200, 200, 200, 200, 200, 200, 200}},
      {"GET", "/metrics", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/kinds", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/kinds/poly_fit", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/presets", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/whoami", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/jobs", "", {401, 401, 401, 200, 200, 200, 200}},
      {"GET", "/v1/jobs/" + job, "", {401, 401, 401, 200, 200, 200, 404}},
      {"GET", "/v1/jobs/" + job + "/result", "", {401, 401, 401, 200, 200, 200, 404}},
      {"GET", "/v1/jobs/" + job + "/result?table=/fits", "", {401, 401, 401, 200, 200, 200, 404}},
      {"GET", "/v1/jobs/" + job + "/request", "", {401, 401, 401, 200, 200, 200, 404}},
      {"GET", "/v1/compare?ids=" + job + "," + job2, "", {401, 401, 401, 200, 200, 200, 404}},
      {"PATCH", "/v1/jobs/" + job, R"({"note":"checked"})", {401, 401, 401, 403, 200, 200, 404}},
      {"PATCH", "/v1/jobs/" + job2, R"({"note":"mine?"})", {401, 401, 401, 403, 403, 200, 404}},
      {"POST", "/v1/jobs/" + job + "/cancel", "", {401, 401, 401, 403, 409, 409, 404}},
      {"POST", "/v1/jobs/" + job2 + "/cancel", "", {401, 401, 401, 403, 403, 409, 404}},
      {"POST", "/v1/jobs", fit, {401, 401, 401, 403, 202, 202, 202}},
      {"GET", "/v1/audit", "", {401, 401, 401, 403, 403, 200, 200}},
  };
  for (const auto& row : rows) {
    for (size_t i = 0; i < callers.size(); ++i) {
      EXPECT_EQ(Call(c, row.method, row.path, callers[i], row.body), row.expect[i])
          << row.method << " " << row.path << " as caller #" << i;
    }
  }
  // The other project's admin sees none of p1's jobs or audit entries.
  auto theirs = json::parse(c.Get("/v1/jobs", Bearer(other))->body);
  for (const auto& j : theirs["items"]) EXPECT_EQ(j["project"], "p2");
  auto audit = json::parse(c.Get("/v1/audit", Bearer(other))->body);
  for (const auto& e : audit["items"]) EXPECT_EQ(e["project"], "p2");
  // p1's audit trail names who did what.
  audit = json::parse(c.Get("/v1/audit", Bearer(admin))->body);
  std::set<std::string> actions;
  for (const auto& e : audit["items"])
    actions.insert(e["action"].get<std::string>() + ":" + e["actor"].get<std::string>());
  EXPECT_TRUE(actions.count("submit:walt"));
  EXPECT_TRUE(actions.count("edit:walt"));
  EXPECT_TRUE(actions.count("edit:ada"));
  EXPECT_TRUE(std::any_of(actions.begin(), actions.end(), [](const std::string& a) {
    return a.rfind("token_revoke:cli:", 0) == 0;
  }));
  auto unauthorized = c.Get("/v1/jobs");
  EXPECT_EQ(unauthorized->get_header_value("WWW-Authenticate"), "Bearer realm=\"cablessail\"");
}

TEST_F(TeamTest, TokensNeverAppearInLogsMetricsProblemsOrTheDatabase) {
  const std::string writer = Token("walt", "p1", "writer");
  const std::string log = dir.File("server.log");
  std::string first_line;
  {
    ServerProcess server(db, {"--auth", "required"}, log);
    first_line = server.first_line();
    auto c = server.Client();
    const std::string job = Submit(c, writer, Fit("l", {}));
    Wait(c, writer, job);
    const auto metrics = c.Get("/metrics", Bearer(writer));
    ASSERT_EQ(metrics->status, 200);
    EXPECT_EQ(metrics->body.find(writer), std::string::npos);
    const auto bad = c.Get("/v1/jobs", Bearer(writer + "x"));
    EXPECT_EQ(bad->status, 401);
    EXPECT_EQ(bad->body.find(writer), std::string::npos);
    EXPECT_EQ(c.Get("/v1/jobs/nope", Bearer(writer))->body.find(writer), std::string::npos);
    EXPECT_EQ(server.Stop(), 0);
  }
  EXPECT_EQ(first_line.find(writer), std::string::npos);
  EXPECT_EQ(ReadFile(log).find(writer), std::string::npos);
  const std::string secret_part = writer.substr(4);
  for (const auto* suffix : {"", "-wal", "-shm"}) {
    const std::string bytes = ReadFile(db + suffix);
    EXPECT_EQ(bytes.find(secret_part), std::string::npos) << db + suffix;
  }
  EXPECT_EQ(RunCli("token list --db " + db).out.find(secret_part), std::string::npos);
}

TEST_F(TeamTest, TwoUsersInTwoProjectsAtOnceSeeOnlyTheirOwnRuns) {
  const std::string alice = Token("alice", "sails", "writer");
  const std::string bob = Token("bob", "booms", "writer");
  ServerProcess server(db, {"--auth", "required"});
  std::map<std::string, std::vector<std::string>> ids;
  std::vector<std::thread> users;
  std::mutex mutex;
  for (const auto& [who, token] : {std::pair{"alice", alice}, std::pair{"bob", bob}}) {
    users.emplace_back([&, who = std::string(who), token = token] {
      auto c = server.Client();
      for (int i = 0; i < 15; ++i) {
        auto id = Submit(c, token, Fit(who + " " + std::to_string(i), {who}));
        std::lock_guard lock(mutex);
        ids[who].push_back(id);
      }
    });
  }
  for (auto& t : users) t.join();
  auto c = server.Client();
  for (const auto& [who, token, project, mine, theirs] :
       {std::tuple{"alice", alice, "sails", ids["alice"], ids["bob"]},
        std::tuple{"bob", bob, "booms", ids["bob"], ids["alice"]}}) {
    const auto page = json::parse(c.Get("/v1/jobs?limit=100", Bearer(token))->body);
    std::set<std::string> seen;
    for (const auto& j : page["items"]) {
      EXPECT_EQ(j["project"], project);
      EXPECT_EQ(j["created_by"], who);
      seen.insert(j["id"].get<std::string>());
    }
    EXPECT_EQ(seen, std::set<std::string>(mine.begin(), mine.end()));
    for (const auto& id : theirs) {
      EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str(), Bearer(token))->status, 404);
      EXPECT_EQ(Call(c, "POST", "/v1/jobs/" + id + "/cancel", token), 404);
      EXPECT_EQ(Call(c, "PATCH", "/v1/jobs/" + id, token, R"({"name":"mine now"})"), 404);
    }
    // Asking for the other project by name finds nothing either.
    const std::string other = std::string(project) == "sails" ? "booms" : "sails";
    EXPECT_TRUE(
        json::parse(c.Get(("/v1/jobs?project=" + other).c_str(), Bearer(token))->body)["items"]
            .empty());
  }
}

TEST_F(TeamTest, SqlInjectionStringsInEveryFilterAreRejectedOrMatchNothing) {
  ServerProcess server(db);
  auto c = server.Client();
  const std::string id = Submit(c, "", Fit("plain", {"x"}));
  Wait(c, "", id);
  const std::vector<std::string> attacks = {"' OR '1'='1",
                                            "\" OR 1=1 --",
                                            "'; DROP TABLE jobs; --",
                                            "1) OR (1=1",
                                            "x' UNION SELECT * FROM tokens --",
                                            "%' OR 1=1 --",
                                            "\\'; DELETE FROM results; --"};
  const std::vector<std::string> params = {"state",
                                           "kind",
                                           "tag",
                                           "name",
                                           "created_by",
                                           "project",
                                           "spec_hash",
                                           "created_after",
                                           "created_before",
                                           "finished_after",
                                           "finished_before",
                                           "order_by",
                                           "view",
                                           "limit",
                                           "cursor",
                                           "where"};
  for (const auto& param : params) {
    for (const auto& attack : attacks) {
      for (const std::string& value : {attack, "/spec/orders=" + attack, "/result/best/a<" + attack,
                                       "/spec/" + attack + "=1"}) {
        if (param != "where" && value != attack) continue;
        const std::string path = "/v1/jobs?" + param + "=" + UrlEncode(value);
        auto r = c.Get(path.c_str());
        ASSERT_TRUE(r) << path;
        if (r->status == 422) {
          EXPECT_EQ(json::parse(r->body)["errors"][0]["path"], "/query/" + param) << path;
        } else {
          EXPECT_EQ(r->status, 200) << path << " " << r->body;
          EXPECT_TRUE(json::parse(r->body)["items"].empty()) << path;
        }
      }
    }
  }
  // Everything is still there.
  auto all = json::parse(c.Get("/v1/jobs")->body);
  ASSERT_EQ(all["items"].size(), 1u);
  EXPECT_EQ(c.Get(("/v1/jobs/" + id + "/result").c_str())->status, 200);
}

TEST_F(TeamTest, SearchEditCompareAndExport) {
  ServerProcess server(db);
  auto c = server.Client();
  const auto a = Submit(c, "", Fit("sail line one", {"sweep", "march"}, 2));
  const auto b = Submit(c, "", Fit("sail line two", {"sweep"}, 3));
  const auto d = Submit(c, "", Fit("boom", {"march"}, 5));
  for (const auto& id : {a, b, d}) ASSERT_EQ(Wait(c, "", id)["state"], "succeeded");
  const auto ids = [&](const std::string& query) {
    auto r = c.Get(("/v1/jobs?" + query).c_str());
    EXPECT_EQ(r->status, 200) << query << " " << r->body;
    std::vector<std::string> out;
    const auto page = json::parse(r->body);  // kept: a loop over a temporary's member dangles
    for (const auto& j : page["items"]) out.push_back(j["id"]);
    return out;
  };
  using V = std::vector<std::string>;
  EXPECT_EQ(ids("tag=sweep&tag=march"), V({a}));  // all tags must match
  EXPECT_EQ(ids("tag=sweep"), V({b, a}));
  EXPECT_EQ(ids("name=LINE"), V({b, a}));
  EXPECT_EQ(ids("created_by=local&kind=poly_fit&state=succeeded"), V({d, b, a}));
  EXPECT_EQ(ids("created_by=someone"), V({}));
  // Typed filters on spec and result by JSON pointer; = inside the value is kept.
  EXPECT_EQ(ids("where=/spec/y/a/1=3"), V({a}));  // arrays of scalars are whole values; index
  EXPECT_EQ(ids("where=/result/fits/0/coefficients/1%3E2.5"), V({d, b}));
  EXPECT_EQ(
      ids("where=/result/fits/0/coefficients/1%3E2.5&where=/result/fits/0/coefficients/1%3C4"),
      V({b}));
  EXPECT_EQ(ids("where=/result/best/a=1&order_by=/result/fits/0/coefficients/1"), V({a, b, d}));
  EXPECT_EQ(ids("order_by=-/result/fits/0/coefficients/1&limit=2"), V({d, b}));
  EXPECT_EQ(ids("created_after=2000-01-01&finished_before=2999-12-31T00:00:00Z"), V({d, b, a}));
  EXPECT_EQ(ids("created_before=2000-01-01"), V({}));
  // Offset cursor for a non-default order.
  auto page = json::parse(c.Get("/v1/jobs?order_by=created_at&limit=2")->body);
  ASSERT_TRUE(page["next_cursor"].is_string());
  EXPECT_EQ(ids("order_by=created_at&limit=2&cursor=" + page["next_cursor"].get<std::string>()),
            V({d}));
  // Bad filters name their parameter.
  for (const auto& [query, param] : std::vector<std::pair<std::string, std::string>>{
           {"where=/nope=1", "/query/where"},
           {"where=/spec/a", "/query/where"},
           {"created_after=yesterday", "/query/created_after"},
           {"order_by=name", "/query/order_by"},
           {"state=a&state=b", "/query/state"},
           {"spec_hash=zz", "/query/spec_hash"}}) {
    auto r = c.Get(("/v1/jobs?" + query).c_str());
    ASSERT_EQ(r->status, 422) << query;
    EXPECT_EQ(json::parse(r->body)["errors"][0]["path"], param) << query;
  }
  // view=summary leaves the spec out.
  const auto summary = json::parse(c.Get("/v1/jobs?view=summary")->body);
  ASSERT_EQ(summary["items"].size(), 3u);
  for (const auto& j : summary["items"]) EXPECT_FALSE(j.contains("spec"));

  // PATCH: name, tags, note; If-Match with a stale ETag → 412; spec is immutable.
  auto got = c.Get(("/v1/jobs/" + a).c_str());
  const std::string etag = got->get_header_value("ETag");
  auto r =
      c.Patch(("/v1/jobs/" + a).c_str(), {{"If-Match", etag}},
              R"({"name":"renamed","tags":["keep"],"note":"reviewed by ada"})", "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  auto patched = json::parse(r->body);
  EXPECT_EQ(patched["name"], "renamed");
  EXPECT_EQ(patched["tags"], json({"keep"}));
  EXPECT_EQ(patched["note"], "reviewed by ada");
  EXPECT_NE(r->get_header_value("ETag"), etag);
  r = c.Patch(("/v1/jobs/" + a).c_str(), {{"If-Match", etag}}, R"({"name":"lost update"})",
              "application/json");
  EXPECT_EQ(r->status, 412);
  r = c.Patch(("/v1/jobs/" + a).c_str(), R"({"spec":{}})", "application/json");
  ASSERT_EQ(r->status, 422);
  EXPECT_EQ(json::parse(r->body)["errors"][0]["path"], "/spec");
  r = c.Patch(("/v1/jobs/" + a).c_str(), R"({"tags":["no spaces"]})", "application/json");
  EXPECT_EQ(r->status, 422);
  EXPECT_EQ(ids("tag=keep"), V({a}));
  EXPECT_EQ(ids("tag=march"), V({d}));

  // Compare: spec differences as pointers, key results side by side.
  r = c.Get(("/v1/compare?ids=" + a + "," + b).c_str());
  ASSERT_EQ(r->status, 200) << r->body;
  const auto cmp = json::parse(r->body);
  ASSERT_EQ(cmp["spec_differences"].size(), 1u);
  EXPECT_EQ(cmp["spec_differences"][0]["pointer"], "/spec/y/a");
  EXPECT_EQ(cmp["spec_differences"][0]["values"][0], json({1, 3, 5, 7, 9}));
  EXPECT_FALSE(cmp["same_spec_hash"]);
  EXPECT_EQ(c.Get(("/v1/compare?ids=" + a).c_str())->status, 422);
  EXPECT_EQ(c.Get(("/v1/compare?ids=" + a + ",jnope").c_str())->status, 404);

  // A result table as CSV.
  r = c.Get(("/v1/jobs/" + a + "/result?table=/fits").c_str(), {{"Accept", "text/csv"}});
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type").rfind("text/csv", 0), 0u);
  EXPECT_EQ(r->body.substr(0, r->body.find("\r\n")),
            "coefficients,condition_number,order,r2,rmse_fit,rmse_validation,y");
  EXPECT_EQ(std::count(r->body.begin(), r->body.end(), '\n'), 3);
  r = c.Get(("/v1/jobs/" + a + "/result?table=/summary").c_str(), {{"Accept", "text/csv"}});
  EXPECT_EQ(r->status, 422);
  r = c.Get(("/v1/jobs/" + a + "/result?table=/nope").c_str(), {{"Accept", "text/csv"}});
  EXPECT_EQ(r->status, 422);

  // The job as a request: resubmitting it reproduces the spec hash, and `run` accepts it.
  r = c.Get(("/v1/jobs/" + b + "/request").c_str());
  ASSERT_EQ(r->status, 200);
  const auto request = json::parse(r->body);
  auto again = c.Post("/v1/jobs", request.dump(), "application/json");
  ASSERT_EQ(again->status, 202);
  EXPECT_EQ(json::parse(again->body)["spec_hash"],
            json::parse(c.Get(("/v1/jobs/" + b).c_str())->body)["spec_hash"]);
  std::ofstream(dir.File("req.json")) << request.dump();
  EXPECT_EQ(RunCli("run " + dir.File("req.json")).status, 0);
}

TEST_F(TeamTest, SubmissionsAreRateLimitedPerToken) {
  const std::string a = Token("a", "p", "writer"), b = Token("b", "p", "writer");
  ServerProcess server(db,
                       {"--auth", "required", "--submit-rate-per-s", "0.5", "--submit-burst", "2"});
  auto c = server.Client();
  const std::string body = Fit("x", {}).dump();
  EXPECT_EQ(Call(c, "POST", "/v1/jobs", a, body), 202);
  EXPECT_EQ(Call(c, "POST", "/v1/jobs", a, body), 202);
  auto r = c.Post("/v1/jobs", Bearer(a), body, "application/json");
  ASSERT_EQ(r->status, 429);
  const int retry = std::stoi(r->get_header_value("Retry-After"));
  EXPECT_GE(retry, 1);
  EXPECT_LE(retry, 2);
  EXPECT_EQ(Call(c, "POST", "/v1/jobs", b, body), 202);  // another token has its own budget
  EXPECT_EQ(Call(c, "GET", "/v1/jobs", a), 200);         // reads are not limited
}

TEST_F(TeamTest, SweepsAreScopedByProjectAndOwner) {
  const std::string walt = Token("walt", "p1", "writer"), wes = Token("wes", "p1", "writer"),
                    ada = Token("ada", "p1", "admin"), otto = Token("otto", "p2", "admin");
  ServerProcess server(db, {"--auth", "required"});
  auto c = server.Client();
  const std::string sweep = R"({"kind": "poly_fit", "base": {"x": [0, 1, 2], "y": {"a": [1, 2, 3]},
      "orders": [1]}, "axes": [{"path": "/y/a/2", "values": [3, 4]}]})";
  auto r = c.Post("/v1/sweeps", Bearer(walt), sweep, "application/json");
  ASSERT_EQ(r->status, 202) << r->body;
  const std::string id = json::parse(r->body)["id"];
  const std::string at = "/v1/sweeps/" + id;
  EXPECT_EQ(Call(c, "GET", at, wes), 200);
  EXPECT_EQ(Call(c, "GET", at + "/table", wes), 200);
  EXPECT_EQ(Call(c, "GET", at, otto), 404);  // another project: not found, everywhere
  EXPECT_EQ(Call(c, "GET", at + "/table", otto), 404);
  EXPECT_EQ(Call(c, "POST", at + "/cancel", otto, "{}"), 404);
  EXPECT_EQ(Call(c, "POST", at + "/cancel", wes, "{}"), 403);  // a writer: only its own
  EXPECT_EQ(Call(c, "POST", at + "/retry", ada, "{}"), 202);   // an admin: any in its project
  const auto p2 = json::parse(c.Get("/v1/sweeps", Bearer(otto))->body);
  EXPECT_EQ(p2["items"].size(), 0u);
  const auto p1 = json::parse(c.Get("/v1/sweeps", Bearer(wes))->body);
  EXPECT_EQ(p1["items"].size(), 1u);
  // The children are the project's jobs, by their creator; p2 sees none of them.
  const auto kids = json::parse(c.Get(("/v1/jobs?sweep=" + id).c_str(), Bearer(walt))->body);
  ASSERT_EQ(kids["items"].size(), 2u);
  EXPECT_EQ(kids["items"][0]["created_by"], "walt");
  EXPECT_EQ(
      json::parse(c.Get(("/v1/jobs?sweep=" + id).c_str(), Bearer(otto))->body)["items"].size(), 0u);
  // The same points in p2 are not linked to p1's results.
  r = c.Post("/v1/sweeps", Bearer(otto), sweep, "application/json");
  ASSERT_EQ(r->status, 202);
  EXPECT_EQ(json::parse(r->body)["reused"], 0);
}

TEST_F(TeamTest, RefusesToServeANetworkAddressWithoutAuth) {
  const auto cli = RunCli("serve --db " + db + " --host 0.0.0.0 --port 0", true);
  EXPECT_EQ(cli.status, 2);
  EXPECT_NE(cli.out.find("refusing to serve 0.0.0.0 without authentication"), std::string::npos)
      << cli.out;
  EXPECT_NE(RunCli("serve --db " + db + " --host 127.0.0.1 --port 0 --tls-cert x", true).status, 0);
}

TEST_F(TeamTest, ServesHttpsWithASelfSignedCertificate) {
  const std::string cert = dir.File("cert.pem"), key = dir.File("key.pem");
  const std::string cmd =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
      "-addext subjectAltName=IP:127.0.0.1 -keyout " +
      key + " -out " + cert + " >/dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string admin = Token("ada", "p", "admin");
  ServerProcess server(db, {"--auth", "required", "--tls-cert", cert, "--tls-key", key});
  EXPECT_EQ(server.first_line().find("https://"), server.first_line().find("listening on ") + 13);
  httplib::SSLClient tls("127.0.0.1", server.port());
  tls.set_ca_cert_path(cert.c_str());
  tls.enable_server_certificate_verification(true);
  auto r = tls.Get("/healthz");
  ASSERT_TRUE(r) << httplib::to_string(r.error());
  EXPECT_EQ(r->status, 200);
  r = tls.Post("/v1/jobs", Bearer(admin), Fit("over tls", {}).dump(), "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 202);
  httplib::Client plain("127.0.0.1", server.port());
  plain.set_read_timeout(2, 0);
  auto p = plain.Get("/healthz");
  EXPECT_TRUE(!p || p->status != 200);  // no cleartext on the TLS port
  EXPECT_NE(
      RunCli("serve --db " + db + " --port 0 --tls-cert " + key + " --tls-key " + cert).status, 0);
}

TEST_F(TeamTest, PurgeRemovesOldFinishedJobsButKeepsTaggedOnesWhenAsked) {
  std::string tagged, plain;
  {
    ServerProcess server(db);
    auto c = server.Client();
    tagged = Submit(c, "", Fit("keep me", {"paper"}));
    plain = Submit(c, "", Fit("scratch", {}));
    Wait(c, "", tagged);
    Wait(c, "", plain);
  }
  std::this_thread::sleep_for(1500ms);
  auto dry = RunCli("purge --db " + db + " --older-than 1s --dry-run");
  ASSERT_EQ(dry.status, 0);
  EXPECT_NE(dry.out.find("would purge 2"), std::string::npos) << dry.out;
  EXPECT_EQ(RunCli("purge --db " + db + " --older-than 90d").out.find("purged 0"), 0u);
  auto kept = RunCli("purge --db " + db + " --older-than 1s --keep-tagged");
  EXPECT_NE(kept.out.find("purged 1"), std::string::npos) << kept.out;
  EXPECT_NE(kept.out.find(plain), std::string::npos);
  EXPECT_EQ(RunCli("purge --db " + db + " --older-than 1s --project other").out.find("purged 0"),
            0u);
  EXPECT_EQ(RunCli("purge --db " + db + " --older-than soon").status, 2);
  ServerProcess server(db);
  auto c = server.Client();
  EXPECT_EQ(c.Get(("/v1/jobs/" + plain).c_str())->status, 404);
  EXPECT_EQ(c.Get(("/v1/jobs/" + tagged + "/result").c_str())->status, 200);
}

}  // namespace
}  // namespace cablessail
