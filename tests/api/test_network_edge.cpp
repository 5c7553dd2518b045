// The network edge against the real binary and a real SQLite file: only the configured Host names
// are answered (DNS rebinding), and a stored artifact name never reaches outside <db>.results/.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "jobs/core/canonical.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using testing::Body;
using testing::kSmallFit;
using testing::Post;
using testing::ServerProcess;
using testing::WaitFor;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class NetworkEdgeTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("edge.db");

  // GET `path` with `host` as the Host header (httplib sends ours when one is given).
  static httplib::Result GetAs(const ServerProcess& server, const std::string& host,
                               const std::string& path = "/v1/jobs") {
    auto c = server.Client();
    return c.Get(path.c_str(), {{"Host", host}});
  }
};

TEST_F(NetworkEdgeTest, AnswersOnlyItsOwnNamesWithAuthOff) {
  ServerProcess server(db, {"--workers", "0"});
  const std::string port = std::to_string(server.port());
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
  // A page at attacker.example whose name now resolves to 127.0.0.1.
  auto r = GetAs(server, "attacker.example:" + port);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 421);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  const json problem = Body(r);
  EXPECT_EQ(problem["type"], "urn:cablessail:problem:misdirected-request");
  EXPECT_EQ(problem["errors"][0]["path"], "/headers/Host");
  EXPECT_EQ(problem["detail"].get<std::string>().find(id), std::string::npos);
  EXPECT_EQ(GetAs(server, "attacker.example")->status, 421);
  EXPECT_EQ(GetAs(server, "attacker.example", "/")->status, 421) << "the dashboard too";
  EXPECT_EQ(GetAs(server, "localhost:1")->status, 421) << "another port";
  auto cancel = c.Post(("/v1/jobs/" + id + "/cancel").c_str(),
                       {{"Host", "attacker.example:" + port}, {"X-Requested-With", "x"}}, "",
                       "application/json");
  EXPECT_EQ(cancel->status, 421);
  EXPECT_EQ(Body(c.Get(("/v1/jobs/" + id).c_str()))["state"], "queued");
  // How the CLI, the Python client, curl and a browser on this machine name it.
  for (const std::string& host :
       {"localhost:" + port, "127.0.0.1:" + port, "[::1]:" + port, "LocalHost:" + port}) {
    EXPECT_EQ(GetAs(server, host)->status, 200) << host;
  }
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

TEST_F(NetworkEdgeTest, AllowedHostsReplaceTheDefaults) {
  ServerProcess server(db,
                       {"--workers", "0", "--allowed-hosts", "jobs.example.org,127.0.0.1:9999"});
  const std::string port = std::to_string(server.port());
  EXPECT_EQ(GetAs(server, "jobs.example.org")->status, 200) << "as nginx passes $host";
  EXPECT_EQ(GetAs(server, "JOBS.example.org:8443")->status, 200) << "a name alone: any port";
  EXPECT_EQ(GetAs(server, "127.0.0.1:9999")->status, 200);
  EXPECT_EQ(GetAs(server, "127.0.0.1:" + port)->status, 421) << "the defaults are replaced";
  EXPECT_EQ(GetAs(server, "attacker.example")->status, 421);
}

TEST_F(NetworkEdgeTest, WithAuthRequiredTheListIsOptional) {
  {
    ServerProcess server(db, {"--workers", "0", "--auth", "required"});
    EXPECT_EQ(GetAs(server, "jobs.example.org", "/healthz")->status, 200);
    EXPECT_EQ(GetAs(server, "jobs.example.org")->status, 401) << "a token decides";
  }
  ServerProcess server(
      db, {"--workers", "0", "--auth", "required", "--allowed-hosts", "jobs.example.org"});
  EXPECT_EQ(GetAs(server, "jobs.example.org", "/healthz")->status, 200);
  EXPECT_EQ(GetAs(server, "other.example.org", "/healthz")->status, 421);
}

TEST_F(NetworkEdgeTest, AnInvalidAllowedHostIsRefusedAtStart) {
  const std::string cmd =
      std::string(CABLESSAIL_BINARY) + " serve --db " + db + " --port 0 --allowed-hosts 'a b' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  char line[512] = {};
  const std::string out = fgets(line, sizeof line, p) ? line : "";
  EXPECT_NE(pclose(p), 0);
  EXPECT_NE(out.find("allowed-hosts"), std::string::npos) << out;
}

// The row of a finished job made to name "../secret.json", as a crafted backup restored by an
// admin would: the server neither serves that file nor lets purge delete it, and logs why.
TEST_F(NetworkEdgeTest, AnArtifactNameOutsideTheResultsFolderIsRefused) {
  const std::string log = dir.File("server.log");
  ServerProcess server(db, {"--workers", "1", "--result-inline-bytes", "100"}, log);
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
  ASSERT_EQ(WaitFor(c, id, {"succeeded", "failed"})["state"], "succeeded");
  ASSERT_EQ(c.Get(("/v1/jobs/" + id + "/result").c_str())->status, 200);
  const std::string secret_path = dir.File("secret.json");
  const std::string secret = "{\"secret\":\"the admin's own file\"}";
  std::ofstream(secret_path) << secret;
  sqlite3* h = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &h), SQLITE_OK);
  sqlite3_busy_timeout(h, 5000);
  const std::string sql = "UPDATE results SET artifact = '../secret.json', artifact_bytes = " +
                          std::to_string(secret.size()) + ", artifact_sha256 = '" +
                          jobs::Sha256Hex(secret) +
                          "' WHERE job_seq = (SELECT seq FROM jobs WHERE id = '" + id + "')";
  ASSERT_EQ(sqlite3_exec(h, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_changes(h), 1) << "the job's result is an artifact";
  sqlite3_close(h);

  auto r = c.Get(("/v1/jobs/" + id + "/result").c_str());
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 500);
  EXPECT_EQ(r->body.find("the admin's own file"), std::string::npos) << r->body;
  r = c.Get(("/v1/jobs/" + id + "/result?table=/secret").c_str());
  EXPECT_NE(r->status, 200);
  EXPECT_EQ(r->body.find("the admin's own file"), std::string::npos) << r->body;

  const std::string purge = std::string(CABLESSAIL_BINARY) + " purge --older-than 0s --db " + db +
                            " 2>>" + dir.File("purge.log");
  EXPECT_EQ(std::system(purge.c_str()), 0);
  EXPECT_EQ(c.Get(("/v1/jobs/" + id).c_str())->status, 404) << "the job was purged";
  EXPECT_TRUE(std::filesystem::exists(secret_path)) << "purge deleted a file outside the folder";
  EXPECT_EQ(ReadFile(secret_path), secret);
  EXPECT_NE(ReadFile(log).find("integrity error"), std::string::npos) << ReadFile(log);
  EXPECT_NE(ReadFile(dir.File("purge.log"))
                .find("integrity error: the database names result "
                      "artifact \"../secret.json\""),
            std::string::npos)
      << ReadFile(dir.File("purge.log"));
}

}  // namespace
}  // namespace cablessail
