// The Slurm executor against a real two-node Slurm (deploy/slurm/up.sh: n1, n2 on this machine)
// and a real server over HTTP with a real SQLite file: sweeps as job arrays equal to the local
// executor's table to the bit, a sampling sweep's statistics text (Sobol' indices too) equal to
// the local one's byte for byte, K-child chunks spread over both nodes, cancel of queued and
// running work (scancel seen in squeue), a truncated result file never ingested, and a service
// killed mid-sweep that re-attaches on restart and runs nothing twice. Skipped only when
// CABLESSAIL_NO_SLURM is set.
#include <gtest/gtest.h>

#include <stdlib.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "jobs/slurm/slurm_process.hpp"
#include "tests/support/sanitizer_scale.hpp"
#include "tests/support/sc_tolerance_sweep.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using testing::ServerProcess;

bool g_slurm_up = false;
std::string g_slurm_error;

jobs::ProcessResult Cmd(const std::vector<std::string>& argv, double timeout_s = 60) {
  return jobs::RunProcess(argv, timeout_s);
}

// The processes of our Slurm tasks: each task's slurmstepd, everything under it, and any
// run-chunk on the shared folder (orphaned when its stepd died first).
std::vector<pid_t> OurTaskProcesses(const std::string& job_ids, const std::string& shared) {
  std::map<pid_t, pid_t> parent;
  std::set<pid_t> ours;
  std::istringstream procs(Cmd({"ps", "-eo", "pid=,ppid=,args="}).out);
  for (std::string line; std::getline(procs, line);) {
    std::istringstream fields(line);
    pid_t pid = 0, ppid = 0;
    if (!(fields >> pid >> ppid)) continue;
    parent[pid] = ppid;
    bool mine = line.find("run-chunk " + shared) != std::string::npos;
    std::istringstream jobs(job_ids);
    for (std::string job; jobs >> job;) {
      mine |= line.find("slurmstepd: [" + job + ".") != std::string::npos;
    }
    if (mine) ours.insert(pid);
  }
  std::vector<pid_t> out;
  for (const auto& [pid, ppid] : parent) {
    for (pid_t up = pid; up > 1; up = parent.count(up) ? parent[up] : 0) {
      if (ours.count(up)) {
        out.push_back(pid);
        break;
      }
    }
  }
  return out;
}

json Post(httplib::Client& c, const std::string& path, const json& body, int* status = nullptr) {
  auto r = c.Post(path.c_str(), body.dump(), "application/json");
  if (!r) return nullptr;
  if (status) *status = r->status;
  return json::parse(r->body);
}

json Get(httplib::Client& c, const std::string& path) {
  auto r = c.Get(path.c_str());
  return r && r->status == 200 ? json::parse(r->body) : json(nullptr);
}

template <typename F>
bool WaitUntil(F done, std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit * testing::kDeadlineFactor;
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

json WaitForSweep(httplib::Client& c, const std::string& id, const std::set<std::string>& states,
                  std::chrono::milliseconds limit = 90s) {
  json s;
  WaitUntil([&] { return states.count((s = Get(c, "/v1/sweeps/" + id)).value("state", "")) > 0; },
            limit);
  return s;
}

std::vector<json> Children(httplib::Client& c, const std::string& sweep) {
  const json page = Get(c, "/v1/jobs?view=summary&limit=1000&sweep=" + sweep);
  return page.is_null() ? std::vector<json>{} : page["items"].get<std::vector<json>>();
}

// A child's result (child: an item of Children()).
json ChildResult(httplib::Client& c, const json& child) {
  return Get(c, "/v1/jobs/" + child["id"].get<std::string>() + "/result");
}

// Slurm id → state and node of every task named "cablessail" (squeue keeps ended ones a while).
std::map<std::string, std::pair<std::string, std::string>> SlurmTasks() {
  std::map<std::string, std::pair<std::string, std::string>> out;
  const auto r = Cmd({"squeue", "-h", "-r", "-t", "all", "-n", "cablessail", "-o", "%i %T %N"});
  std::istringstream in(r.out);
  for (std::string id, state, node; in >> id >> state;) {
    std::getline(in, node);
    out[id] = {state, node.empty() ? "" : node.substr(1)};
  }
  return out;
}

// A mission_check sweep over the margin: `points` children of a few ms each.
json MarginSweep(int points) {
  return {
      {"kind", "mission_check"},
      {"base", {{"spacecraft", "solar_cruiser"}, {"control", "attitude"}, {"roll_method", "none"}}},
      {"axes", {{{"path", "/margin"}, {"range", {{"from", 1}, {"to", 3}, {"points", points}}}}}},
      {"collect",
       {{"outcome", "/outcome"},
        {"tension_n", "/required_tension_n"},
        {"stroke_m", "/cable_displacement_m"},
        {"binding", "/binding/pitch_yaw"}}},
      {"reuse", "never"}};
}

// Rows of a table without the job ids (which differ between two servers).
json RowsWithoutIds(const json& table) {
  json rows = table["rows"];
  for (auto& row : rows) row.erase(row.size() - 1);
  return rows;
}

// A sampling sweep of Solar Cruiser's tension under a normal cable-radius tolerance (a few ms a
// child): `sampling` "sobol" over the radius alone, or "saltelli" over the radius and the margin
// (samples × 4 children).
json ToleranceSweep(const std::string& sampling, int samples) {
  json body = testing::ScToleranceSweep(sampling, samples, sampling == "saltelli");
  body["reuse"] = "never";
  return body;
}

// The statistics text of a finished sweep (the bytes the server sends), or "" on an error.
std::string StatisticsText(httplib::Client& c, const std::string& id) {
  const std::string path =
      "/v1/sweeps/" + id + "/statistics?column=tension_n&above=95&quantiles=0.05,0.5,0.95";
  auto r = c.Get(path.c_str());
  return r && r->status == 200 ? r->body : "";
}

// Both tolerance sweeps (sobol: 256 children; saltelli: 48 base samples, 192 children) on one
// server, and their statistics texts.
std::vector<std::string> ToleranceStatistics(httplib::Client& c, const std::string& executor,
                                             std::vector<std::string>& ids) {
  std::vector<std::string> out;
  for (const auto& [sampling, samples] :
       {std::pair<std::string, int>{"sobol", 256}, {"saltelli", 48}}) {
    json body = ToleranceSweep(sampling, samples);
    if (!executor.empty()) body["executor"] = executor;
    int status = 0;
    const json s = Post(c, "/v1/sweeps", body, &status);
    EXPECT_EQ(status, 202) << s.dump();
    ids.push_back(s.value("id", ""));
  }
  for (const auto& id : ids) {
    EXPECT_EQ(WaitForSweep(c, id, {"succeeded", "failed"}, 120s)["state"], "succeeded") << id;
    out.push_back(StatisticsText(c, id));
  }
  return out;
}

// Occupies nodes with a sleeping job each, so what is submitted next stays PENDING there.
class Blockers {
 public:
  explicit Blockers(std::vector<std::string> nodes = {"n1", "n2"}) {
    for (const auto& node : nodes) {
      const auto r = Cmd({"sbatch", "--parsable", "--job-name=blocker", "--exclusive", "-w", node,
                          "-o", "/dev/null", "--wrap", "sleep 300"});
      ids_.push_back(r.out.substr(0, r.out.find_first_of(";\n")));
    }
    WaitUntil(
        [&] {
          const auto r = Cmd({"squeue", "-h", "-n", "blocker", "-t", "R", "-o", "%i"});
          return std::count(r.out.begin(), r.out.end(), '\n') == static_cast<long>(ids_.size());
        },
        20s);
  }
  ~Blockers() { Release(); }
  void Release() {
    if (ids_.empty()) return;
    std::vector<std::string> argv = {"scancel"};
    argv.insert(argv.end(), ids_.begin(), ids_.end());
    Cmd(argv);
    ids_.clear();
  }

 private:
  std::vector<std::string> ids_;
};

class SlurmExecutorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (getenv("CABLESSAIL_NO_SLURM")) return;
    const auto r = Cmd({"bash", std::string(CABLESSAIL_SOURCE_DIR) + "/deploy/slurm/up.sh"}, 300);
    g_slurm_up = r.ok();
    g_slurm_error = r.err;
    const auto at = r.out.find("SLURM_CONF=");
    if (at != std::string::npos) {
      const std::string conf = r.out.substr(at + 11, r.out.find('\n', at) - at - 11);
      setenv("SLURM_CONF", conf.c_str(), 1);
    }
  }
  void SetUp() override {
    if (getenv("CABLESSAIL_NO_SLURM"))
      GTEST_SKIP() << "CABLESSAIL_NO_SLURM is set: Slurm executor tests skipped";
    ASSERT_TRUE(g_slurm_up) << "deploy/slurm/up.sh failed: " << g_slurm_error;
  }
  std::unique_ptr<ServerProcess> Serve(const std::string& db, std::vector<std::string> args = {}) {
    std::vector<std::string> all = {"--executor",         "slurm",
                                    "--slurm-partition",  "debug",
                                    "--slurm-shared-dir", dir.File("shared")};
    all.insert(all.end(), args.begin(), args.end());
    return std::make_unique<ServerProcess>(db, all, dir.File("server.err"));
  }
  std::string ServerLog() {
    std::ifstream in(dir.File("server.err"));
    return {std::istreambuf_iterator<char>(in), {}};
  }
  cablessail::testing::TempDir dir;
};

TEST_F(SlurmExecutorTest, FiftyPointSweepEqualsTheLocalTableBitForBit) {
  json local_table, slurm_table;
  {
    ServerProcess local(dir.File("local.db"), {"--workers", "2"});
    auto c = local.Client();
    const json s = Post(c, "/v1/sweeps", MarginSweep(50));
    ASSERT_EQ(WaitForSweep(c, s["id"], {"succeeded", "failed"})["state"], "succeeded");
    local_table = Get(c, "/v1/sweeps/" + s["id"].get<std::string>() + "/table");
    EXPECT_EQ(Children(c, s["id"])[0]["executor"], "local");
  }
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "5"});
  auto c = server->Client();
  json body = MarginSweep(50);
  body["executor"] = "slurm";
  const json s = Post(c, "/v1/sweeps", body);
  ASSERT_EQ(WaitForSweep(c, s["id"], {"succeeded", "failed"})["state"], "succeeded");
  slurm_table = Get(c, "/v1/sweeps/" + s["id"].get<std::string>() + "/table");
  EXPECT_EQ(RowsWithoutIds(slurm_table).dump(), RowsWithoutIds(local_table).dump());
  EXPECT_EQ(slurm_table["columns"], local_table["columns"]);
  // One array of ten tasks, five children each, in index order.
  std::set<std::string> arrays;
  for (const auto& j : Children(c, s["id"])) {
    EXPECT_EQ(j["executor"], "slurm");
    EXPECT_EQ(j["attempt"], 1);
    const std::string sid = j["slurm_job_id"];
    arrays.insert(sid.substr(0, sid.find('_')));
    EXPECT_EQ(sid.substr(sid.find('_') + 1), std::to_string(j["sweep_index"].get<int>() / 5));
  }
  EXPECT_EQ(arrays.size(), 1u);
}

TEST_F(SlurmExecutorTest, SamplingSweepStatisticsEqualTheLocalOnesToTheLastDigit) {
  std::vector<std::string> local;
  {
    ServerProcess server(dir.File("local.db"), {"--workers", "2"});
    auto c = server.Client();
    std::vector<std::string> ids;
    local = ToleranceStatistics(c, "", ids);
  }
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "16"});
  auto c = server->Client();
  std::vector<std::string> ids;
  const std::vector<std::string> slurm = ToleranceStatistics(c, "slurm", ids);
  ASSERT_EQ(local.size(), 2u);
  ASSERT_EQ(slurm.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_FALSE(local[i].empty()) << i;
    EXPECT_EQ(slurm[i], local[i]) << (i == 0 ? "sobol" : "saltelli");
  }
  // The documents hold what the comparison is about: every child, quantiles, the probability
  // with its convergence, and on the saltelli design the indices of both axes.
  for (const auto& text : local) {
    const json s = json::parse(text);
    EXPECT_EQ(s["complete"], true);
    EXPECT_EQ(s["missing"], 0);
    EXPECT_EQ(s["quantiles"].size(), 3u);
    EXPECT_GT(s["exceedance"]["events"].get<int>(), 0);
    EXPECT_FALSE(s["convergence"]["rows"].empty());
  }
  const json sobol = json::parse(local[0]), saltelli = json::parse(local[1]);
  EXPECT_EQ(sobol["count"], 256);
  EXPECT_FALSE(sobol.contains("sobol"));
  EXPECT_EQ(saltelli["count"], 48 * 4);
  EXPECT_EQ(saltelli["sobol_base_samples"], 48);
  EXPECT_EQ(saltelli["sobol"].size(), 2u) << saltelli.dump();
  for (const auto& id : ids) {
    const auto children = Children(c, id);
    EXPECT_FALSE(children.empty());
    for (const auto& j : children) EXPECT_EQ(j["executor"], "slurm") << j.dump();
  }
}

TEST_F(SlurmExecutorTest, ArrayTasksSpreadOverBothNodesInChunksOfK) {
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "3"});
  auto c = server->Client();
  json body = MarginSweep(30);  // 10 tasks on 2 × 4 CPUs: both nodes get some
  body["executor"] = "slurm";
  const json s = Post(c, "/v1/sweeps", body);
  ASSERT_EQ(WaitForSweep(c, s["id"], {"succeeded", "failed"})["state"], "succeeded");
  std::map<std::string, int> per_task;
  std::string array;
  for (const auto& j : Children(c, s["id"])) {
    const std::string sid = j["slurm_job_id"];
    ++per_task[sid];
    array = sid.substr(0, sid.find('_'));
  }
  EXPECT_EQ(per_task.size(), 10u);
  for (const auto& [task, n] : per_task) EXPECT_EQ(n, 3) << task;
  std::set<std::string> nodes;
  // A task's results are in before its process has quite left Slurm (COMPLETING).
  EXPECT_TRUE(WaitUntil(
      [&] {
        nodes.clear();
        bool all_completed = true;
        for (const auto& [id, state_node] : SlurmTasks()) {
          if (id.rfind(array + "_", 0) != 0) continue;
          all_completed &= state_node.first == "COMPLETED";
          nodes.insert(state_node.second);
        }
        return all_completed;
      },
      10s));
  EXPECT_EQ(nodes, (std::set<std::string>{"n1", "n2"}));
}

TEST_F(SlurmExecutorTest, PerRequestSlurmIsA422WithoutSlurmAndRoutingSendsBigSweeps) {
  {
    ServerProcess local(dir.File("local.db"));
    auto c = local.Client();
    json body = MarginSweep(3);
    body["executor"] = "slurm";
    int status = 0;
    const json p = Post(c, "/v1/sweeps", body, &status);
    EXPECT_EQ(status, 422);
    EXPECT_EQ(p["errors"][0]["path"], "/executor");
  }
  auto server = Serve(dir.File("slurm.db"), {"--slurm-route-min-points", "4"});
  auto c = server->Client();
  const json small = Post(c, "/v1/sweeps", MarginSweep(3));
  const json big = Post(c, "/v1/sweeps", MarginSweep(4));
  ASSERT_EQ(WaitForSweep(c, small["id"], {"succeeded"})["state"], "succeeded");
  ASSERT_EQ(WaitForSweep(c, big["id"], {"succeeded"})["state"], "succeeded");
  EXPECT_EQ(Children(c, small["id"])[0]["executor"], "local");
  EXPECT_EQ(Children(c, big["id"])[0]["executor"], "slurm");
  int status = 0;
  json bad = MarginSweep(3);
  bad["executor"] = "pbs";
  EXPECT_EQ(Post(c, "/v1/sweeps", bad, &status)["errors"][0]["path"], "/executor");
  EXPECT_EQ(status, 422);
}

TEST_F(SlurmExecutorTest, CancelOfAQueuedSweepScancelsItsPendingTasks) {
  Blockers blockers;
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "5"});
  auto c = server->Client();
  json body = MarginSweep(10);
  body["executor"] = "slurm";
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  std::set<std::string> tasks;
  ASSERT_TRUE(WaitUntil(
      [&] {
        tasks.clear();
        for (const auto& j : Children(c, id)) {
          if (j["slurm_job_id"].is_string()) tasks.insert(j["slurm_job_id"].get<std::string>());
        }
        return tasks.size() == 2;
      },
      10s));
  for (const auto& t : tasks) EXPECT_EQ(SlurmTasks()[t].first, "PENDING") << t;
  const auto cancel_at = std::chrono::steady_clock::now();
  Post(c, "/v1/sweeps/" + id + "/cancel", json::object());
  // A cancelled array element that never started leaves squeue at once (unless it is the last).
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto now = SlurmTasks();
        for (const auto& t : tasks) {
          if (now.count(t) && now.at(t).first != "CANCELLED") return false;
        }
        return true;
      },
      5s));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - cancel_at).count();
  EXPECT_LT(seconds, 1.0) << "scancel took " << seconds << " s";
  EXPECT_EQ(WaitForSweep(c, id, {"cancelled"}, 5s)["state"], "cancelled");
  for (const auto& j : Children(c, id)) EXPECT_EQ(j["state"], "cancelled");
  std::string scancelled;  // the executor logs each scancel with its task ids
  std::istringstream log(ServerLog());
  for (std::string line; std::getline(log, line);) {
    if (line.rfind("cablessail slurm: scancel ", 0) == 0) scancelled += line.substr(25);
  }
  for (const auto& t : tasks) EXPECT_NE(scancelled.find(" " + t + " "), std::string::npos) << t;
  blockers.Release();  // nothing of the sweep may run afterwards
  std::this_thread::sleep_for(1500ms);
  for (const auto& j : Children(c, id)) EXPECT_EQ(j["state"], "cancelled");
}

TEST_F(SlurmExecutorTest, CancelOfARunningSweepScancelsItsRunningTasks) {
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "1"});
  auto c = server->Client();
  // nn_fk children train for about a minute: they are running when the cancel comes.
  const json body = {{"kind", "nn_fk"},
                     {"executor", "slurm"},
                     {"base",
                      {{"boom", {{"preset", "solar_cruiser"}}},
                       {"model", "ccsub"},
                       {"samples", 20000},
                       {"layers", 2},
                       {"nodes", 32},
                       {"epochs", 200},
                       {"optimizer", "adam"}}},
                     {"axes", {{{"path", "/seed"}, {"values", {1, 2}}}}}};
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  std::set<std::string> tasks;
  ASSERT_TRUE(WaitUntil(
      [&] {
        tasks.clear();
        for (const auto& j : Children(c, id)) {
          if (j["state"] == "running") tasks.insert(j["slurm_job_id"].get<std::string>());
        }
        return tasks.size() == 2;
      },
      15s));
  const auto cancel_at = std::chrono::steady_clock::now();
  Post(c, "/v1/sweeps/" + id + "/cancel", json::object());
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto now = SlurmTasks();
        for (const auto& t : tasks) {
          if (now.at(t).first != "CANCELLED") return false;
        }
        return true;
      },
      5s));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - cancel_at).count();
  EXPECT_LT(seconds, 1.0) << "scancel took " << seconds << " s";
  EXPECT_EQ(WaitForSweep(c, id, {"cancelled"}, 5s)["state"], "cancelled");
  for (const auto& j : Children(c, id)) EXPECT_EQ(j["state"], "cancelled");
}

TEST_F(SlurmExecutorTest, ATruncatedResultFileIsNeverIngested) {
  // Each child's first attempt leaves half a result file (jobs/slurm/slurm_files.cpp failpoint).
  setenv("CABLESSAIL_FAILPOINT", "truncate_result_attempt_1", 1);
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "2"});
  unsetenv("CABLESSAIL_FAILPOINT");
  auto c = server->Client();
  json body = MarginSweep(4);
  body["executor"] = "slurm";
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  ASSERT_EQ(WaitForSweep(c, id, {"succeeded", "failed"})["state"], "succeeded");
  for (const auto& j : Children(c, id)) {
    EXPECT_EQ(j["attempt"], 2) << "the truncated first result must not count";
    const json result = ChildResult(c, j);
    EXPECT_TRUE(result["outcome"] == "pass" || result["outcome"] == "fail") << result.dump();
  }
  const std::string log = ServerLog();
  int rejected = 0;
  for (auto at = log.find("rejected result file"); at != std::string::npos;
       at = log.find("rejected result file", at + 1))
    ++rejected;
  EXPECT_EQ(rejected, 4) << log;
  EXPECT_NE(log.find("header says"), std::string::npos) << log;
}

TEST_F(SlurmExecutorTest, AResultOverTheStoredLimitFailsTheChildOnceAsLocally) {
  // A mission_check result is ~26 kB; the limit holds for results that come back from Slurm too.
  auto server = Serve(dir.File("slurm.db"), {"--max-result-bytes", "1000"});
  auto c = server->Client();
  json body = MarginSweep(2);
  body["executor"] = "slurm";
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  ASSERT_EQ(WaitForSweep(c, id, {"succeeded", "failed"})["state"], "failed");
  for (const auto& j : Children(c, id)) {
    EXPECT_EQ(j["state"], "failed");
    EXPECT_EQ(j["attempt"], 1) << "a result too large is not retried";
    EXPECT_EQ(j["error"]["reason"], "result_too_large") << j.dump();
  }
}

TEST_F(SlurmExecutorTest, LargeResultsFromSlurmAreKeptAsArtifactFilesAsLocally) {
  const std::string db = dir.File("slurm.db");
  auto server = Serve(db, {"--result-inline-bytes", "1000"});  // a mission_check result: ~26 kB
  auto c = server->Client();
  json body = MarginSweep(3);
  body["executor"] = "slurm";
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  ASSERT_EQ(WaitForSweep(c, id, {"succeeded", "failed"})["state"], "succeeded");
  for (const auto& j : Children(c, id)) {
    const json result = ChildResult(c, j);
    EXPECT_TRUE(result["outcome"] == "pass" || result["outcome"] == "fail") << result.dump();
  }
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(db + ".results")) {
    EXPECT_EQ(e.path().extension(), ".json") << e.path();
    ++files;
  }
  EXPECT_EQ(files, 3);
}

TEST_F(SlurmExecutorTest, AServiceKilledMidSweepReattachesAndRunsNothingTwice) {
  const std::string db = dir.File("slurm.db");
  Blockers blockers;
  auto server = Serve(db, {"--slurm-chunk", "4"});
  std::string id;
  std::map<std::string, std::string> slurm_ids;  // child → Slurm id before the kill
  {
    auto c = server->Client();
    json body = MarginSweep(20);
    body["executor"] = "slurm";
    id = Post(c, "/v1/sweeps", body)["id"];
    ASSERT_TRUE(WaitUntil(
        [&] {
          slurm_ids.clear();
          for (const auto& j : Children(c, id)) {
            if (j["slurm_job_id"].is_string()) slurm_ids[j["id"]] = j["slurm_job_id"];
          }
          return slurm_ids.size() == 20;
        },
        10s));
  }
  server->Kill();  // kill -9 while its five tasks wait in Slurm
  blockers.Release();
  // The tasks run and write their results while no service is watching.
  ASSERT_TRUE(WaitUntil(
      [&] {
        const auto now = SlurmTasks();
        for (const auto& [child, sid] : slurm_ids) {
          if (!now.count(sid) || now.at(sid).first != "COMPLETED") return false;
        }
        return true;
      },
      60s));
  server = Serve(db, {"--slurm-chunk", "4"});
  auto c = server->Client();
  ASSERT_EQ(WaitForSweep(c, id, {"succeeded", "failed"}, 30s)["state"], "succeeded");
  for (const auto& j : Children(c, id)) {
    EXPECT_EQ(j["attempt"], 1) << "resubmitted";
    EXPECT_EQ(j["slurm_job_id"], slurm_ids[j["id"]]);
  }
  int arrays = 0;
  for (const auto& [sid, state_node] : SlurmTasks()) {
    arrays +=
        sid.rfind(slurm_ids.begin()->second.substr(0, slurm_ids.begin()->second.find('_')) + "_",
                  0) == 0;
  }
  EXPECT_EQ(arrays, 5);
}

TEST_F(SlurmExecutorTest, ASlurmdKilledMidArrayRequeuesItsChildrenAndTheyFinish) {
  Blockers n1_busy({"n1"});  // the array starts on n2
  auto server = Serve(dir.File("slurm.db"), {"--slurm-chunk", "1"});
  auto c = server->Client();
  const json body = {{"kind", "nn_fk"},
                     {"executor", "slurm"},
                     {"base",
                      {{"boom", {{"preset", "solar_cruiser"}}},
                       {"model", "ccsub"},
                       // ~10 s per child: running when the node dies
                       {"samples", 20000 / testing::kWorkDivisor},
                       {"layers", 2},
                       {"nodes", 32},
                       {"epochs", 400},
                       {"optimizer", "adam"}}},
                     {"axes", {{{"path", "/seed"}, {"values", {1, 2}}}}},
                     {"collect", {{"loss", "/validation_loss"}}}};
  const std::string id = Post(c, "/v1/sweeps", body)["id"];
  std::set<std::string> tasks;
  ASSERT_TRUE(WaitUntil(
      [&] {
        tasks.clear();
        for (const auto& j : Children(c, id)) {
          if (j["state"] == "running") tasks.insert(j["slurm_job_id"].get<std::string>());
        }
        return tasks.size() == 2;
      },
      20s));
  // "Node n2 dies": its slurmd, and the task processes under it, killed with SIGKILL.
  const std::string base =
      getenv("CABLESSAIL_SLURM_BASE") ? getenv("CABLESSAIL_SLURM_BASE") : "/tmp/cablessail-slurm";
  std::ifstream pid_file(base + "/run/slurmd-n2.pid");
  pid_t slurmd = 0;
  pid_file >> slurmd;
  ASSERT_GT(slurmd, 0);
  const auto ids = Cmd({"squeue", "-h", "-r", "-n", "cablessail", "-o", "%A"});
  ASSERT_TRUE(Cmd({"kill", "-9", std::to_string(slurmd)}).ok());
  // A slurmstepd outlives its slurmd, and the batch shell may not have exec'd run-chunk yet
  // when we look, so one ps snapshot can miss a task that then finishes. Kill our stepds and
  // every process below them, and look again until two scans in a row find nothing.
  int killed = 0;
  for (int quiet = 0, scan = 0; quiet < 2 && scan < 50; ++scan) {
    const auto victims = OurTaskProcesses(ids.out, dir.File("shared"));
    if (victims.empty()) {
      ++quiet;
    } else {
      quiet = 0;
      std::vector<std::string> kill = {"kill", "-9"};
      for (const pid_t pid : victims) kill.push_back(std::to_string(pid));
      Cmd(kill);  // some may have exited meanwhile
      killed += static_cast<int>(victims.size());
    }
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_GE(killed, 4) << "two stepds and two run-chunks on n2";
  n1_busy.Release();
  const json s = WaitForSweep(c, id, {"succeeded", "failed"}, 150s);
  Cmd({"bash", std::string(CABLESSAIL_SOURCE_DIR) + "/deploy/slurm/up.sh"}, 120);  // n2 back
  ASSERT_EQ(s["state"], "succeeded") << ServerLog();
  for (const auto& j : Children(c, id)) {
    EXPECT_EQ(j["attempt"], 2) << "resubmitted once";
    EXPECT_EQ(tasks.count(j["slurm_job_id"]), 0u) << "ran under a new Slurm id";
    EXPECT_TRUE(ChildResult(c, j)["summary"].is_string());
  }
  EXPECT_NE(ServerLog().find("after a node failure"), std::string::npos) << ServerLog();
}

}  // namespace
}  // namespace cablessail
