// The server on a hostile network, against the real binary and a real SQLite file: the WAL stays
// bounded, a full disk is survived, oversized and malformed requests are clean 4xx problems,
// metrics cannot be poisoned, cross-site forms cannot change state, backups restore, an old
// database migrates, and kill -9 in a loop loses no acknowledged job.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "jobs/core/canonical.hpp"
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

// Raw bytes to the server; everything it answers until it closes (or `timeout`).
std::string Exchange(int port, const std::string& request, std::chrono::milliseconds timeout = 3s) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    return "";
  }
  timeval tv{static_cast<time_t>(timeout.count() / 1000),
             static_cast<suseconds_t>(timeout.count() % 1000 * 1000)};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  // No half-close: httplib 0.11 drops a request whose sender has shut down writing. Requests
  // say "Connection: close", so the server closes after answering.
  std::string out;
  char buf[65536];
  ssize_t n;
  while ((n = recv(fd, buf, sizeof buf, 0)) > 0) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

int StatusOf(const std::string& response) {
  return response.rfind("HTTP/1.1 ", 0) == 0 ? std::stoi(response.substr(9, 3)) : 0;
}

// The first response's body (Content-Length bytes after the header).
json BodyOf(const std::string& response) {
  const auto header_end = response.find("\r\n\r\n");
  const auto at = response.find("Content-Length: ");
  const size_t length = at < header_end ? std::stoul(response.substr(at + 16)) : 0;
  return json::parse(response.substr(header_end + 4, length));
}

std::int64_t FileSize(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 ? st.st_size : -1;
}

std::int64_t RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoll(line.substr(6));
  }
  return -1;
}

std::string Sql1(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* s = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(h, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW) {
    const auto* text = sqlite3_column_text(s, 0);
    out = text ? reinterpret_cast<const char*>(text) : "";
  }
  sqlite3_finalize(s);
  sqlite3_close(h);
  return out;
}

class RobustTest : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  std::string db = dir.File("robust.db");
};

TEST_F(RobustTest, WalStaysBoundedUnderTenThousandSubmissions) {
  ServerProcess server(db, {"--workers", "2"});
  std::atomic<std::int64_t> max_wal{0};
  std::atomic<bool> done{false};
  std::thread sampler([&] {
    while (!done) {
      max_wal = std::max<std::int64_t>(max_wal, FileSize(db + "-wal"));
      std::this_thread::sleep_for(20ms);
    }
  });
  std::vector<std::thread> clients;
  std::atomic<int> accepted{0};
  for (int t = 0; t < 4; ++t) {
    clients.emplace_back([&, t] {
      auto c = server.Client();
      for (int i = 0; i < 2500; ++i) {
        json req = kSmallFit;
        req["name"] = "wal-" + std::to_string(t) + "-" + std::to_string(i);
        if (auto r = Post(c, "/v1/jobs", req); r && r->status == 202) ++accepted;
      }
    });
  }
  for (auto& t : clients) t.join();
  done = true;
  sampler.join();
  EXPECT_EQ(accepted, 10000);
  // 1000 frames of 4 KiB trigger a checkpoint; the WAL is reused after it, and cut back to the
  // journal_size_limit (4 MiB). Before checkpoints worked, 5,000 jobs left a 181 MB WAL.
  EXPECT_LT(max_wal, 16 << 20) << "largest WAL seen: " << max_wal;
  auto c = server.Client();
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (FileSize(db + "-wal") > 0 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(FileSize(db + "-wal"), 0) << "an idle server truncates its WAL";
  const auto metrics = c.Get("/metrics")->body;
  EXPECT_NE(metrics.find("cablessail_wal_bytes 0\n"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("cablessail_wal_checkpoints_total{mode=\"truncate\"}"), std::string::npos);
  std::printf("max WAL during 10,000 submissions: %lld bytes\n", static_cast<long long>(max_wal));
}

// A small tmpfs that the test fills up. Needs root (mount); skipped otherwise.
class FullDisk {
 public:
  explicit FullDisk(const std::string& path, const std::string& size = "8m") : path_(path) {
    std::filesystem::create_directories(path);
    mounted_ = mount("tmpfs", path.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~FullDisk() {
    if (mounted_) umount2(path_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }
  void Fill() {
    std::FILE* f = std::fopen((path_ + "/filler").c_str(), "w");
    std::vector<char> block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
    }
    std::fclose(f);
  }
  void Free() { std::filesystem::remove(path_ + "/filler"); }

 private:
  std::string path_;
  bool mounted_ = false;
};

// With `args` for the server: the finish of a running job meets a full disk.
// `check` runs on the database's path before the small disk goes.
void DiskFullKeepsTheResultAnswers507AndRecovers(
    const cablessail::testing::TempDir& dir, std::vector<std::string> args,
    const std::function<void(const std::string&)>& check = nullptr) {
  FullDisk disk(dir.File("small"));
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  const std::string small_db = dir.File("small") + "/full.db";
  args.insert(args.end(), {"--workers", "1"});
  ServerProcess server(small_db, args);
  auto c = server.Client();
  // ~0.5 s of prb solves, so the disk fills while it runs.
  const json sweep = {{"kind", "tension_sweep"},
                      {"spec",
                       {{"boom", {{"preset", "solar_cruiser"}}},
                        {"models", {"prb"}},
                        {"tension_n", {{"from", 0}, {"to", 60}, {"points", 3000}}}}}};
  const std::string id = Body(Post(c, "/v1/jobs", sweep))["id"];
  ASSERT_EQ(WaitFor(c, id, {"running"})["state"], "running");
  disk.Fill();
  // The finish cannot be written: the job stays running (result held in memory), healthz says so.
  json health;
  for (int i = 0; i < 100; ++i) {
    health = Body(c.Get("/healthz"));
    if (health["disk_full"] == true) break;
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_EQ(health["disk_full"], true);
  EXPECT_EQ(health["status"], "degraded");
  // Long enough for the sweep (~0.5 s) to finish computing: its finish is failing and retried.
  std::this_thread::sleep_for(3s);
  EXPECT_EQ(Body(c.Get(("/v1/jobs/" + id).c_str()))["state"], "running");
  json other = kSmallFit;
  other["name"] = "while full";
  auto r = Post(c, "/v1/jobs", other);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 507);
  EXPECT_EQ(r->get_header_value("Retry-After"), "5");
  EXPECT_EQ(Body(r)["status"], 507);
  EXPECT_NE(c.Get("/metrics")->body.find("cablessail_disk_full 1"), std::string::npos);
  // Space comes back: the kept result is written, on its first attempt, and submissions work.
  disk.Free();
  const auto job = WaitFor(c, id, {"succeeded", "failed"});
  EXPECT_EQ(job["state"], "succeeded");
  EXPECT_EQ(job["attempt"], 1);
  ASSERT_EQ(c.Get(("/v1/jobs/" + id + "/result").c_str())->status, 200);
  EXPECT_EQ(Post(c, "/v1/jobs", other)->status, 202);
  EXPECT_EQ(Body(c.Get("/healthz"))["disk_full"], false);
  if (check) check(small_db);
}

TEST_F(RobustTest, DiskFullKeepsTheResultAnswers507AndRecovers) {
  DiskFullKeepsTheResultAnswers507AndRecovers(dir, {});
}

// The same when the result goes to an artifact file: that write meets the full disk.
TEST_F(RobustTest, DiskFullWhileWritingAResultArtifactIsRetriedTheSameWay) {
  DiskFullKeepsTheResultAnswers507AndRecovers(
      dir, {"--result-inline-bytes", "1000"}, [](const std::string& small_db) {
        std::error_code ec;
        int files = 0;
        for (const auto& e : std::filesystem::directory_iterator(small_db + ".results", ec)) {
          EXPECT_EQ(e.path().extension(), ".json") << "a temporary file was left: " << e.path();
          ++files;
        }
        EXPECT_EQ(files, 1) << "the one result, written once space came back";
      });
}

// After a 507 the disk stays reported full while no space comes back, though the reaper's,
// claims' and heartbeats' commits succeed meanwhile; freeing space (past the 16 MiB threshold
// on this 32 MiB disk) clears it without any write.
TEST_F(RobustTest, DiskFullStaysReportedUntilSpaceComesBack) {
  FullDisk disk(dir.File("small"), "32m");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  ServerProcess server(dir.File("small") + "/full.db", {"--workers", "1"});
  auto c = server.Client();
  ASSERT_EQ(Post(c, "/v1/jobs", kSmallFit)->status, 202);
  disk.Fill();
  json other = kSmallFit;
  other["name"] = "while full";
  ASSERT_EQ(Post(c, "/v1/jobs", other)->status, 507);
  const auto until = std::chrono::steady_clock::now() + 10s;
  int checks = 0;
  while (std::chrono::steady_clock::now() < until) {
    const json health = Body(c.Get("/healthz"));
    ASSERT_EQ(health["disk_full"], true) << "after " << checks << " checks: " << health;
    ASSERT_EQ(health["status"], "degraded");
    ++checks;
    std::this_thread::sleep_for(250ms);
  }
  EXPECT_NE(c.Get("/metrics")->body.find("cablessail_disk_full 1"), std::string::npos);
  disk.Free();
  EXPECT_EQ(Body(c.Get("/healthz"))["disk_full"], false);
  EXPECT_EQ(Body(c.Get("/healthz"))["status"], "ok");
}

TEST_F(RobustTest, ChunkedBodiesObeyTheBodyLimit) {
  ServerProcess server(db, {"--workers", "0", "--max-body-bytes", "100000"});
  const std::string host = "Host: 127.0.0.1:" + std::to_string(server.port()) + "\r\n";
  std::string request = "POST /v1/jobs HTTP/1.1\r\n" + host +
                        "Content-Type: application/json\r\n"
                        "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
  const std::string chunk(65536, ' ');
  for (int i = 0; i < 800; ++i) request += "10000\r\n" + chunk + "\r\n";  // 50 MiB
  request += "0\r\n\r\n";
  // Growth, not an absolute figure: a sanitizer build starts tens of MiB higher.
  const std::int64_t rss_before_kb = RssKb(server.pid());
  const auto response = Exchange(server.port(), request);
  ASSERT_EQ(StatusOf(response), 413) << response.substr(0, 300);
  EXPECT_EQ(BodyOf(response)["status"], 413);
  EXPECT_LT(RssKb(server.pid()) - rss_before_kb, 30 * 1024) << "the 50 MiB body was buffered";
  // A chunked body under the limit is still read.
  const std::string body = kSmallFit.dump();
  char size[16];
  std::snprintf(size, sizeof size, "%zx", body.size());
  const auto ok =
      Exchange(server.port(), "POST /v1/jobs HTTP/1.1\r\n" + host +
                                  "Content-Type: application/json\r\n"
                                  "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n" +
                                  std::string(size) + "\r\n" + body + "\r\n0\r\n\r\n");
  EXPECT_EQ(StatusOf(ok), 202) << ok;
}

TEST_F(RobustTest, HostileBytesAreClean4xxProblems) {
  ServerProcess server(db, {"--workers", "0"});
  const int port = server.port();
  const auto expect = [&](const std::string& request, int status, const std::string& what) {
    const auto response = Exchange(port, request);
    EXPECT_EQ(StatusOf(response), status) << what << "\n" << response.substr(0, 400);
    if (StatusOf(response) != status) return json::object();
    const auto problem = BodyOf(response);
    EXPECT_EQ(problem["status"], status) << what;
    EXPECT_FALSE(problem["detail"].get<std::string>().empty()) << what;
    EXPECT_NE(response.find("Content-Type: application/problem+json"), std::string::npos) << what;
    return problem;
  };
  const std::string end =
      " HTTP/1.1\r\nHost: localhost:" + std::to_string(port) + "\r\nConnection: close\r\n";
  auto p = expect("GET /v1/jobs/%FF%FE" + end + "\r\n", 400, "bad UTF-8 in the path");
  EXPECT_EQ(p["errors"][0]["path"], "/path");
  p = expect("GET /v1/jobs?tag=%C3%28" + end + "\r\n", 400, "bad UTF-8 in the query");
  EXPECT_EQ(p["errors"][0]["path"], "/query");
  p = expect("GET /healthz" + end + "X-Note: \xff\xfe\r\n\r\n", 400, "bad UTF-8 in a header");
  EXPECT_EQ(p["errors"][0]["path"], "/headers/X-Note");
  expect("GET /v1/jobs/ab%00cd" + end + "\r\n", 400, "NUL in the path");
  const std::string bad_body = "{\"kind\": \"poly_fit\xff\", \"spec\": {}}";
  expect("POST /v1/jobs" + end + "Content-Type: application/json\r\nContent-Length: " +
             std::to_string(bad_body.size()) + "\r\n\r\n" + bad_body,
         400, "bad UTF-8 in the body");
  json tagged = kSmallFit;
  tagged["tags"] = {std::string("a\0b", 3)};
  const std::string tag_body = tagged.dump();
  p = expect("POST /v1/jobs" + end + "Content-Type: application/json\r\nContent-Length: " +
                 std::to_string(tag_body.size()) + "\r\n\r\n" + tag_body,
             422, "NUL in a tag");
  EXPECT_EQ(p["errors"][0]["path"], "/tags/0");
  p = expect("GET /" + std::string(20000, 'a') + end + "\r\n", 414, "URI too long");
  EXPECT_EQ(p["type"], "urn:cablessail:problem:uri-too-long");
  const std::string fit = kSmallFit.dump();
  p = expect("POST /v1/jobs" + end + "Content-Type: application/json\r\nIdempotency-Key: 50%\r\n" +
                 "Content-Length: " + std::to_string(fit.size()) + "\r\n\r\n" + fit,
             422, "a % in Idempotency-Key");
  EXPECT_EQ(p["errors"][0]["path"], "/headers/Idempotency-Key");
}

TEST_F(RobustTest, MetricsLabelsAreBoundedAndEscaped) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  // Made-up methods (one with a quote in it) and routes, in two rounds of 50 with new names: the
  // first round may add the fixed series of `unmatched`/`other` (and their latency histogram),
  // the second must add nothing but digits.
  const auto hostile_round = [&](int first) {
    for (int i = first; i < first + 50; ++i) {
      std::string method = "M";
      method += std::to_string(i);
      method += "\"x HTTP/1.1\r\nConnection: close\r\n\r\n";
      Exchange(server.port(), method, 200ms);  // httplib may not answer a broken request line
      Exchange(server.port(), "GET /nowhere/" + std::to_string(i) +
                                  " HTTP/1.1\r\nHost: localhost:" + std::to_string(server.port()) +
                                  "\r\nConnection: close\r\n\r\n");
    }
    return c.Get("/metrics")->body;
  };
  c.Get("/metrics");  // so the scrape's own series exist before the first count
  const auto after_first = hostile_round(0).size();
  const auto metrics = hostile_round(50);
  EXPECT_LT(metrics.size(), after_first + 200) << "50 more made-up methods and routes grew them";
  EXPECT_EQ(metrics.find("M1"), std::string::npos);
  EXPECT_EQ(metrics.find("nowhere"), std::string::npos);
  EXPECT_NE(metrics.find("route=\"unmatched\",method=\"GET\",status=\"404\""), std::string::npos);
  // Every sample line is name{labels} value, with balanced quotes.
  std::istringstream lines(metrics);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_EQ(std::count(line.begin(), line.end(), '"') % 2, 0) << line;
  }
}

TEST_F(RobustTest, CrossSiteFormsCannotChangeStateAndEveryResponseIsHardened) {
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  const std::string id = Body(Post(c, "/v1/jobs", kSmallFit))["id"];
  const std::string cancel = "/v1/jobs/" + id + "/cancel";
  auto form = c.Post(cancel.c_str(), "x=1", "application/x-www-form-urlencoded");
  EXPECT_EQ(form->status, 415);
  auto bare = c.Post(cancel.c_str(), "", "");
  EXPECT_EQ(bare->status, 403);
  EXPECT_EQ(Body(c.Get(("/v1/jobs/" + id).c_str()))["state"], "queued");
  auto with_header = c.Post(cancel.c_str(), {{"X-Requested-With", "curl"}}, "", "");
  EXPECT_EQ(with_header->status, 200);
  EXPECT_FALSE(with_header->has_header("Access-Control-Allow-Origin"));
  const auto hardened = [](const httplib::Result& r) {
    ASSERT_TRUE(r);
    EXPECT_EQ(r->get_header_value("X-Content-Type-Options"), "nosniff") << r->status;
    EXPECT_EQ(r->get_header_value("Content-Security-Policy"),
              "default-src 'none'; frame-ancestors 'none'")
        << r->status;
  };
  hardened(c.Get("/healthz"));
  hardened(c.Get("/nowhere"));
  hardened(form);
  hardened(bare);
  hardened(c.Post("/v1/jobs", std::string(2 << 20, ' '), "application/json"));
  for (const std::string suffix : {"", "-wal", "-shm"}) {
    struct stat st {};
    ASSERT_EQ(stat((db + suffix).c_str(), &st), 0) << suffix;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << db + suffix;
  }
}

TEST_F(RobustTest, AResultTooLargeToStoreFailsTheJobOnce) {
  ServerProcess server(db, {"--workers", "1", "--max-result-bytes", "2000"});
  auto c = server.Client();
  const json sweep = {{"kind", "tension_sweep"},
                      {"spec",
                       {{"boom", {{"preset", "solar_cruiser"}}},
                        {"tension_n", {{"from", 0}, {"to", 60}, {"points", 200}}}}}};
  const std::string id = Body(Post(c, "/v1/jobs", sweep))["id"];
  const auto job = WaitFor(c, id, {"succeeded", "failed"});
  ASSERT_EQ(job["state"], "failed");
  EXPECT_EQ(job["attempt"], 1);
  EXPECT_EQ(job["error"]["reason"], "result_too_large");
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(Body(c.Get(("/v1/jobs/" + id).c_str()))["attempt"], 1) << "never retried";
}

// A result over --result-inline-bytes is a file beside the database, streamed on GET with its
// stored SHA-256 as ETag; tables, compare, a restart and a backup read it as they read a row.
TEST_F(RobustTest, LargeResultsAreStreamedFromArtifactFiles) {
  const json sweep = {{"kind", "tension_sweep"},
                      {"spec",
                       {{"boom", {{"preset", "solar_cruiser"}}},
                        {"tension_n", {{"from", 0}, {"to", 60}, {"points", 200}}}}}};
  std::string a, b, body;
  {
    ServerProcess server(db, {"--workers", "1", "--result-inline-bytes", "2000"});
    auto c = server.Client();
    a = Body(Post(c, "/v1/jobs", sweep))["id"];
    json other = sweep;
    other["spec"]["tension_n"]["points"] = 150;
    b = Body(Post(c, "/v1/jobs", other))["id"];
    ASSERT_EQ(WaitFor(c, b, {"succeeded", "failed"})["state"], "succeeded");
    ASSERT_EQ(WaitFor(c, a, {"succeeded", "failed"})["state"], "succeeded");
    auto r = c.Get(("/v1/jobs/" + a + "/result").c_str());
    ASSERT_EQ(r->status, 200);
    body = r->body;
    EXPECT_GT(body.size(), 2000u);
    EXPECT_EQ(json::parse(body)["summary"].is_null(), false);
    EXPECT_EQ(r->get_header_value("Content-Length"), std::to_string(body.size()));
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
    const std::string etag = r->get_header_value("ETag");
    EXPECT_EQ(etag, "\"" + jobs::Sha256Hex(body) + "\"");
    EXPECT_EQ(c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"If-None-Match", etag}})->status, 304);
    // A byte range of the file (a client resuming a large download).
    auto part = c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=10-19"}});
    EXPECT_EQ(part->status, 206);
    EXPECT_EQ(part->body, body.substr(10, 10));
    auto outside = c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=99999999-"}});
    EXPECT_EQ(outside->status, 416);
    EXPECT_EQ(outside->get_header_value("Content-Range"), "bytes */" + std::to_string(body.size()));
    EXPECT_EQ(Body(outside)["errors"][0]["path"], "/headers/Range") << outside->body;
    // Elsewhere a Range header is ignored (httplib would cut any body by it).
    auto job = c.Get(("/v1/jobs/" + a).c_str(), {{"Range", "bytes=0-9"}});
    EXPECT_EQ(job->status, 200);
    EXPECT_EQ(Body(job)["id"], a);
    EXPECT_EQ(c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=x-y"}})->status, 416);
    // A last byte past the end means the end; unsatisfiable ranges beside a good one are dropped;
    // several ranges of a file get the whole result (httplib cannot label streamed parts).
    auto tail = c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=5-99999999"}});
    EXPECT_EQ(tail->status, 206);
    EXPECT_EQ(tail->body, body.substr(5));
    EXPECT_EQ(tail->get_header_value("Content-Range"),
              "bytes 5-" + std::to_string(body.size() - 1) + "/" + std::to_string(body.size()));
    auto mixed = c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=0-9,99999999-"}});
    EXPECT_EQ(mixed->status, 206);
    EXPECT_EQ(mixed->body, body.substr(0, 10));
    auto several = c.Get(("/v1/jobs/" + a + "/result").c_str(), {{"Range", "bytes=0-1,5-6"}});
    EXPECT_EQ(several->status, 200);
    EXPECT_EQ(several->body, body);
    EXPECT_TRUE(several->get_header_value("Content-Encoding").empty());
    auto table = c.Get(("/v1/jobs/" + a + "/result?table=/summary").c_str());
    EXPECT_EQ(table->status, 200) << table->body;
    EXPECT_EQ(json::parse(table->body), json::parse(body)["summary"]);
    auto compare = c.Get(("/v1/compare?ids=" + a + "," + b).c_str());
    EXPECT_EQ(compare->status, 200) << compare->body;
    EXPECT_FALSE(Body(compare)["key_results"].empty());
    std::set<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(db + ".results")) {
      files.insert(e.path().filename());
    }
    EXPECT_EQ(files.size(), 2u);
  }
  const std::string copy = dir.File("copy.db");
  ASSERT_EQ(std::system((std::string(CABLESSAIL_BINARY) + " backup --db " + db + " --to " + copy +
                         " >/dev/null")
                            .c_str()),
            0);
  ServerProcess again(db, {"--workers", "0"});
  auto c = again.Client();
  EXPECT_EQ(c.Get(("/v1/jobs/" + a + "/result").c_str())->body, body) << "after a restart";
  // A file lost on the server is said to be lost, never passed off as a result.
  for (const auto& e : std::filesystem::directory_iterator(db + ".results")) {
    if (e.path().filename().string().rfind(a, 0) == 0) std::filesystem::remove(e.path());
  }
  auto lost = c.Get(("/v1/jobs/" + a + "/result").c_str());
  EXPECT_EQ(lost->status, 500);
  EXPECT_NE(Body(lost)["detail"].get<std::string>().find("missing or damaged"), std::string::npos);
  EXPECT_TRUE(lost->get_header_value("ETag").empty());
  again.Stop();
  ServerProcess restored(copy, {"--workers", "0"});
  auto rc = restored.Client();
  EXPECT_EQ(rc.Get(("/v1/jobs/" + a + "/result").c_str())->body, body) << "from the backup";
}

TEST_F(RobustTest, OnlineBackupRestores) {
  ServerProcess server(db, {"--workers", "1"});
  auto c = server.Client();
  std::vector<std::string> ids;
  for (int i = 0; i < 20; ++i) {
    json req = kSmallFit;
    req["name"] = "backup-" + std::to_string(i);
    ids.push_back(Body(Post(c, "/v1/jobs", req))["id"]);
  }
  WaitFor(c, ids.back(), {"succeeded"});
  const std::string copy = dir.File("copy.db");
  const std::string cmd = std::string(CABLESSAIL_BINARY) + " backup --db " + db + " --to " + copy;
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(std::system((cmd + " 2>/dev/null").c_str()), 0) << "never overwrites";
  EXPECT_EQ(Sql1(copy, "PRAGMA integrity_check"), "ok");
  server.Stop();
  ServerProcess restored(copy, {"--workers", "0"});
  auto rc = restored.Client();
  for (const auto& id : ids) {
    EXPECT_EQ(rc.Get(("/v1/jobs/" + id).c_str())->status, 200) << id;
  }
  EXPECT_EQ(rc.Get(("/v1/jobs/" + ids.back() + "/result").c_str())->status, 200);
}

TEST_F(RobustTest, MigratesADatabaseWrittenByThePreviousRelease) {
  // Written by release 0.1.0 (schema version 1): two succeeded jobs, one with a tag and a key.
  std::filesystem::copy_file(CABLESSAIL_SOURCE_DIR "/tests/fixtures/schema1-release-0.1.0.db", db);
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  const auto health = Body(c.Get("/healthz"));
  EXPECT_GE(health["schema_version"].get<int>(), 1);
  const auto list = Body(c.Get("/v1/jobs?tag=fixture"));
  ASSERT_EQ(list["items"].size(), 1u);
  const std::string id = list["items"][0]["id"];
  EXPECT_EQ(list["items"][0]["name"], "fixture line");
  EXPECT_EQ(c.Get(("/v1/jobs/" + id + "/result").c_str())->status, 200);
  EXPECT_EQ(Body(c.Get("/v1/jobs"))["items"].size(), 2u);
  // The old Idempotency-Key still replays.
  json req = json::parse(R"({"kind":"poly_fit","name":"fixture line","tags":["fixture"],
      "spec":{"x":[0,1,2,3,4],"y":{"a":[1,3,5,7,9]},"orders":[1,2]}})");
  auto replay = Post(c, "/v1/jobs", req, {{"Idempotency-Key", "fixture-1"}});
  EXPECT_EQ(replay->status, 200);
  EXPECT_EQ(Body(replay)["id"], id);
  server.Stop();
  EXPECT_EQ(Sql1(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(Sql1(db, "PRAGMA user_version"), std::to_string(health["schema_version"].get<int>()));
}

// kill -9 every 2 s for a minute (CABLESSAIL_CRASH_LOOP_S) while 4 clients submit with keys and
// retry until acknowledged.
TEST_F(RobustTest, CrashLoopLosesNoAcknowledgedJobAndDuplicatesNone) {
  const char* env = std::getenv("CABLESSAIL_CRASH_LOOP_S");
  const double seconds = env ? std::atof(env) : 60.0;
  std::mutex mutex;
  std::map<std::string, std::string> acknowledged;  // key → job id
  std::atomic<bool> stop{false};
  std::atomic<int> port{0}, kills{0}, attempts{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 4; ++t) {
    clients.emplace_back([&, t] {
      for (int i = 0; !stop; ++i) {
        json req = kSmallFit;
        req["name"] = "crash-" + std::to_string(t) + "-" + std::to_string(i);
        const std::string key = "crash-" + std::to_string(t) + "-" + std::to_string(i);
        while (!stop) {  // retry the same key until the server acknowledges it
          ++attempts;
          httplib::Client c("127.0.0.1", port.load());
          c.set_connection_timeout(1);
          c.set_read_timeout(2);
          auto r = Post(c, "/v1/jobs", req, {{"Idempotency-Key", key}});
          if (r && (r->status == 202 || r->status == 200)) {
            std::lock_guard lock(mutex);
            const std::string id = Body(r)["id"];
            auto [it, fresh] = acknowledged.emplace(key, id);
            EXPECT_EQ(it->second, id) << "a replay returned another job for " << key;
            break;
          }
          std::this_thread::sleep_for(20ms);
        }
      }
    });
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    ServerProcess server(db, {"--workers", "2", "--lease-s", "1"});
    port = server.port();
    std::this_thread::sleep_for(2s);
    server.Kill();
    ++kills;
  }
  stop = true;
  for (auto& t : clients) t.join();
  ServerProcess server(db, {"--workers", "0"});
  auto c = server.Client();
  size_t lost = 0;
  for (const auto& [key, id] : acknowledged) {
    if (c.Get(("/v1/jobs/" + id).c_str())->status != 200) ++lost;
  }
  server.Stop();
  const auto stored = std::stoll(Sql1(db, "SELECT count(*) FROM jobs"));
  const auto keys = std::stoll(Sql1(db, "SELECT count(DISTINCT idempotency_key) FROM jobs"));
  EXPECT_EQ(lost, 0u);
  EXPECT_EQ(stored, keys) << "a job without a key or a duplicate";
  EXPECT_GE(static_cast<size_t>(stored), acknowledged.size());
  EXPECT_LE(static_cast<size_t>(stored), acknowledged.size() + 4) << "at most one unacknowledged "
                                                                     "in flight per client";
  EXPECT_EQ(Sql1(db, "PRAGMA integrity_check"), "ok");
  EXPECT_GT(acknowledged.size(), 100u);
  std::printf("crash loop: %d kills, %zu acknowledged, %lld stored, %zu lost, %d attempts\n",
              kills.load(), acknowledged.size(), static_cast<long long>(stored), lost,
              attempts.load());
}

}  // namespace
}  // namespace cablessail
