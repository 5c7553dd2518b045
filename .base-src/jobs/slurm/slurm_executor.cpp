#include "jobs/slurm/slurm_executor.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "jobs/core/problem.hpp"
#include "jobs/slurm/slurm_files.hpp"
#include "jobs/slurm/slurm_process.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {
namespace {

namespace fs = std::filesystem;
constexpr const char* kJobName = "cablessail";

std::string ThisExecutable() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("cablessail") : p.string();
}

// A POSIX shell single-quoted word.
std::string Quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Slurm states after which a task does not run again (REQUEUED and PENDING come back).
bool Terminal(const std::string& state) {
  static const auto& kEnded = *new const std::set<std::string>{
      "COMPLETED", "FAILED",    "CANCELLED", "TIMEOUT",      "NODE_FAIL", "OUT_OF_MEMORY",
      "PREEMPTED", "BOOT_FAIL", "DEADLINE",  "SPECIAL_EXIT", "REVOKED"};
  return kEnded.count(state) > 0;
}

bool Running(const std::string& state) {
  return state == "RUNNING" || state == "COMPLETING" || state == "CONFIGURING";
}

void Log(const std::string& message) {
  std::fprintf(stderr, "cablessail slurm: %s\n", message.c_str());
}

}  // namespace

SlurmExecutor::SlurmExecutor(Store& store, SlurmOptions options)
    : store_(store), options_(std::move(options)) {
  if (options_.binary.empty()) options_.binary = ThisExecutable();
  options_.binary = fs::absolute(options_.binary).string();  // tasks run in their own folder
  options_.shared_dir = fs::absolute(options_.shared_dir).string();
  options_.chunk = std::max(1, options_.chunk);
  options_.max_array = std::max(1, options_.max_array);
}

SlurmExecutor::~SlurmExecutor() { Stop(); }

std::string SlurmExecutor::Dir(const std::string& submission) const {
  return options_.shared_dir + "/" + submission;
}

void SlurmExecutor::Start() {
  fs::create_directories(options_.shared_dir);
  if (auto jobs = Query()) Adopt(*jobs);
  thread_ = std::thread([this] { Loop(); });
}

void SlurmExecutor::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SlurmExecutor::Wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  wake_.notify_all();
}

void SlurmExecutor::Loop() {
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      const bool fast = std::chrono::steady_clock::now() < fast_poll_until_;
      wake_.wait_for(lock,
                     std::chrono::duration<double>(fast ? options_.fast_poll_s : options_.poll_s),
                     [this] { return stopping_ || woken_; });
      if (stopping_) return;
      woken_ = false;
    }
    try {
      Tick();
    } catch (const std::exception& e) {  // a store or file error: try again next poll
      Log(std::string("poll failed: ") + e.what());
    }
  }
}

std::optional<std::map<std::string, SlurmExecutor::SlurmJob>> SlurmExecutor::Query() {
  // -r: one line per array task; -t all: ended ones too (within MinJobAge).
  const auto r =
      RunProcess({"squeue", "-h", "-r", "-t", "all", "-n", kJobName, "-o", "%i|%T|%r|%k"},
                 options_.command_timeout_s);
  if (!r.ok()) {
    ++stats_.command_failures;
    Log("squeue failed: " + r.err);
    return std::nullopt;
  }
  std::map<std::string, SlurmJob> jobs;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    const auto a = line.find('|'), b = line.find('|', a + 1), c = line.find('|', b + 1);
    if (a == std::string::npos || b == std::string::npos || c == std::string::npos) continue;
    jobs[line.substr(0, a)] = {line.substr(a + 1, b - a - 1), line.substr(b + 1, c - b - 1),
                               line.substr(c + 1)};
  }
  return jobs;
}

// After a restart: a submission recorded in the store but not its Slurm ids (the service died
// between sbatch and the write) is found by its comment; one Slurm never saw is released.
void SlurmExecutor::Adopt(const std::map<std::string, SlurmJob>& jobs) {
  std::map<std::string, int> unrecorded;
  for (const auto& row : LiveSlurmRows(store_)) {
    if (!row.slurm_job_id) ++unrecorded[row.submission];
  }
  for (const auto& [sub, n] : unrecorded) {
    std::string array_id;
    bool is_array = false;
    for (const auto& [id, job] : jobs) {
      if (job.comment != sub) continue;
      const auto us = id.find('_');
      array_id = id.substr(0, us);
      is_array = us != std::string::npos;
    }
    if (array_id.empty()) {
      Log("submission " + sub + " never reached Slurm; " + std::to_string(n) + " job(s) requeued");
      ReleaseSubmission(store_, sub);
      continue;
    }
    std::vector<std::pair<std::string, std::string>> ids;
    for (int t = 0; fs::exists(Dir(sub) + "/" + TaskFileName(t)); ++t) {
      for (const auto& c : ReadTaskFile(Dir(sub) + "/" + TaskFileName(t)))
        ids.emplace_back(c.id, is_array ? array_id + "_" + std::to_string(t) : array_id);
    }
    RecordSlurmIds(store_, ids);
    Log("re-attached submission " + sub + " as Slurm job " + array_id);
  }
}

void SlurmExecutor::Tick() {
  ++stats_.polls;
  // A cancel woke us: scancel what the last squeue showed active before asking squeue again.
  if (!last_jobs_.empty()) CancelTasks(last_jobs_);
  const auto jobs = Query();
  if (jobs) {
    last_jobs_ = *jobs;
    bool pending = false;
    // (tasks held by the array's %K throttle wait for a sibling to end, not for the scheduler to
    // place them: they do not keep the fast poll going)
    for (const auto& [id, job] : *jobs)
      pending |= job.state == "PENDING" && job.reason != "JobArrayTaskLimit";
    if (!pending) fast_poll_until_ = {};
  }
  const auto start = std::chrono::steady_clock::now();
  const auto rows = LiveSlurmRows(store_);
  std::set<std::string> ingested;
  Ingest(rows, ingested);  // after squeue: a task squeue saw ended has its files in place
  std::vector<SlurmLiveRow> pending;
  std::set<std::string> subs;
  for (const auto& r : rows) {
    subs.insert(r.submission);
    if (!ingested.count(r.id)) pending.push_back(r);
  }
  if (jobs) Track(pending, *jobs);
  stats_.bookkeeping_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (jobs) CancelTasks(*jobs);  // tasks submitted since the last poll
  // Folders of submissions with nothing left to track.
  for (const auto& sub : live_subs_) {
    if (subs.count(sub)) continue;
    bool active = false;
    if (jobs) {
      for (const auto& [id, job] : *jobs) active |= job.comment == sub && !Terminal(job.state);
    }
    std::error_code ec;
    if (!active)
      fs::remove_all(Dir(sub), ec);
    else
      subs.insert(sub);
  }
  live_subs_ = std::move(subs);
  SubmitQueued();
}

void SlurmExecutor::Ingest(const std::vector<SlurmLiveRow>& rows, std::set<std::string>& ingested) {
  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, std::vector<const SlurmLiveRow*>> by_sub;
  for (const auto& r : rows) {
    if (r.slurm_job_id) by_sub[r.submission].push_back(&r);
  }
  std::vector<SlurmIngest> batch;
  for (const auto& [sub, children] : by_sub) {
    const std::string results = Dir(sub) + "/results/";
    std::error_code ec;
    if (!fs::is_directory(results, ec)) continue;
    for (const auto* r : children) {
      const std::string path = results + ResultFileName(r->id);
      if (!fs::exists(path, ec)) continue;
      std::string why;
      auto result = ReadResultFile(path, &why);
      if (!result) {
        if (rejected_.insert(path).second) {
          ++stats_.rejected;
          Log("rejected result file " + path + ": " + why);
        }
        continue;
      }
      if (result->state == JobState::kSucceeded &&
          result->payload.size() > options_.max_result_bytes) {
        *result = {
            JobState::kFailed,
            ResultTooLarge(result->payload.size(), options_.max_result_bytes).ToJson().dump()};
      }
      batch.push_back({r->id, *r->slurm_job_id, *result, std::nullopt, std::nullopt});
      if (result->state == JobState::kSucceeded) {
        try {  // one parse for the collected columns and the result-number index
          const json doc = json::parse(result->payload);
          batch.back().numbers = Store::NumbersOf(doc);
          batch.back().collected = Collect(r->sweep_id, doc);
        } catch (const std::exception& e) {  // the result stands; its table row shows nulls
          Log(std::string("collecting sweep columns failed: ") + e.what());
        }
      }
      ingested.insert(r->id);
    }
  }
  const auto read = std::chrono::steady_clock::now();
  stats_.ingested += IngestSlurmResults(store_, batch);
  stats_.files_s += std::chrono::duration<double>(read - start).count();
  stats_.store_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - read).count();
}

void SlurmExecutor::Track(const std::vector<SlurmLiveRow>& rows,
                          const std::map<std::string, SlurmJob>& jobs) {
  std::vector<std::pair<std::string, std::string>> lost, timed_out, cancelled;
  std::set<std::string> running, requeued_by_slurm;
  for (const auto& r : rows) {
    if (!r.slurm_job_id) continue;  // being submitted by this thread, or adopted at Start
    const auto it = jobs.find(*r.slurm_job_id);
    if (r.cancel_requested) {
      cancelled.emplace_back(r.id, *r.slurm_job_id);
    } else if (it == jobs.end() || (Terminal(it->second.state) && it->second.state != "TIMEOUT")) {
      // Gone from Slurm, or ended, without a valid result file: its worker was lost.
      lost.emplace_back(r.id, *r.slurm_job_id);
    } else if (it->second.state == "TIMEOUT") {
      timed_out.emplace_back(r.id, *r.slurm_job_id);
    } else if (r.state == JobState::kRunning && it->second.state == "PENDING" &&
               it->second.reason == "BeginTime") {
      // Slurm requeued a task that was running (its node failed) and holds it back ~2 min
      // (we never pass --begin): resubmit its children now, to the nodes that are up.
      lost.emplace_back(r.id, *r.slurm_job_id);
      requeued_by_slurm.insert(*r.slurm_job_id);
    } else if (Running(it->second.state) && r.state == JobState::kQueued) {
      running.insert(*r.slurm_job_id);
    }
  }
  if (!lost.empty()) {
    stats_.requeued += static_cast<std::int64_t>(lost.size());
    Log(std::to_string(lost.size()) +
        " child(ren) ended in Slurm without a result; requeued "
        "(or failed after " +
        std::to_string(options_.max_attempts) + " attempts)");
  }
  EndSlurmChildren(store_, lost, SlurmEnd::kLost, options_.max_attempts);
  if (!requeued_by_slurm.empty()) {
    std::vector<std::string> argv = {"scancel"};
    argv.insert(argv.end(), requeued_by_slurm.begin(), requeued_by_slurm.end());
    std::string list;
    for (const auto& t : requeued_by_slurm) list += " " + t;
    Log("requeued by Slurm after a node failure:" + list +
        "; cancelled there, their children go out again");
    if (!RunProcess(argv, options_.command_timeout_s).ok()) ++stats_.command_failures;
  }
  EndSlurmChildren(store_, timed_out, SlurmEnd::kTimeout, options_.max_attempts);
  EndSlurmChildren(store_, cancelled, SlurmEnd::kCancelled, options_.max_attempts);
  MarkSlurmRunning(store_, {running.begin(), running.end()});
}

void SlurmExecutor::CancelTasks(const std::map<std::string, SlurmJob>& jobs) {
  std::map<std::string, std::set<std::string>> active;  // submission → its live task ids
  for (const auto& [id, job] : jobs) {
    if (!Terminal(job.state) && job.state != "CANCELLED") active[job.comment].insert(id);
  }
  std::vector<std::string> argv = {"scancel"};
  for (const auto& [sub, ids] : active) {
    for (const auto& task : TasksToCancel(store_, sub)) {
      if (ids.count(task) && !scancelled_.count(task)) argv.push_back(task);
    }
  }
  if (scancelled_.size() > 100000) scancelled_.clear();  // a bound; a repeat scancel is harmless
  scancelled_.insert(argv.begin() + 1, argv.end());
  if (argv.size() == 1) return;
  std::string list;
  for (size_t i = 1; i < argv.size(); ++i) list += " " + argv[i];
  Log("scancel" + list + " (their children were cancelled)");
  const auto r = RunProcess(argv, options_.command_timeout_s);
  stats_.scancelled += static_cast<std::int64_t>(argv.size() - 1);
  if (!r.ok()) {
    ++stats_.command_failures;
    Log("scancel failed: " + r.err);
  }
}

void SlurmExecutor::SubmitQueued() {
  for (const auto& claim : ClaimForSlurm(store_, options_.max_array * options_.chunk)) {
    if (!SubmitClaim(claim)) ReleaseSubmission(store_, claim.submission);
  }
}

bool SlurmExecutor::SubmitClaim(const SlurmClaim& claim) {
  const std::string dir = Dir(claim.submission);
  fs::create_directories(dir + "/results");
  const int k = claim.sweep_id ? options_.chunk : 1;
  const int n = static_cast<int>(claim.children.size());
  const int tasks = (n + k - 1) / k;
  for (int t = 0; t < tasks; ++t) {
    const auto first = claim.children.begin() + t * k;
    WriteTaskFile(dir + "/" + TaskFileName(t), {first, first + std::min(k, n - t * k)});
  }
  const std::string script = dir + "/task.sh";
  std::ofstream(script) << "#!/bin/sh\nexec " << Quoted(options_.binary) << " run-chunk "
                        << Quoted(dir) << " \"${SLURM_ARRAY_TASK_ID:-0}\"\n";
  std::vector<std::string> argv = {"sbatch",
                                   "--parsable",
                                   "--job-name=" + std::string(kJobName),
                                   "--comment=" + claim.submission,
                                   "--partition=" + options_.partition,
                                   "--chdir=" + dir,
                                   "--ntasks=1",
                                   "--cpus-per-task=1"};
  if (!options_.account.empty()) argv.push_back("--account=" + options_.account);
  if (!options_.time_limit.empty()) argv.push_back("--time=" + options_.time_limit);
  if (claim.sweep_id) {
    std::string array = "--array=0-";
    array += std::to_string(tasks - 1);
    if (const auto mp = MaxParallel(claim.sweep_id)) {  // max_parallel children → tasks at once
      array += '%';
      array += std::to_string(std::max(1, *mp / k));
    }
    argv.push_back(array);
    argv.push_back("--output=" + dir + "/slurm-%A_%a.out");
  } else {
    argv.push_back("--output=" + dir + "/slurm-%j.out");
  }
  argv.push_back(script);
  const auto r = RunProcess(argv, options_.command_timeout_s);
  const std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
  if (!r.ok() || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    ++stats_.command_failures;
    Log("sbatch failed (" + std::to_string(r.exit_code) + "): " + r.err);
    std::error_code ec;
    fs::remove_all(dir, ec);
    return false;
  }
  std::vector<std::pair<std::string, std::string>> ids;
  for (int i = 0; i < n; ++i) {
    ids.emplace_back(claim.children[i].id, claim.sweep_id ? id + "_" + std::to_string(i / k) : id);
  }
  RecordSlurmIds(store_, ids);
  fast_poll_until_ = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(options_.fast_poll_window_s));
  ++stats_.submissions;
  stats_.children_submitted += n;
  return true;
}

std::optional<std::string> SlurmExecutor::Collect(const std::optional<std::string>& sweep_id,
                                                  const json& result) {
  if (!sweep_id) return std::nullopt;
  auto it = collect_.find(*sweep_id);
  if (it == collect_.end()) {
    const auto text = store_.SweepDefinitionText(*sweep_id);
    if (!text) return std::nullopt;
    if (collect_.size() > 1000) collect_.clear();  // a bound, not an LRU
    it = collect_.emplace(*sweep_id, SweepDefinition::FromJson(json::parse(*text)).collect).first;
  }
  return CollectValues(result, it->second).dump();
}

std::optional<int> SlurmExecutor::MaxParallel(const std::optional<std::string>& sweep_id) {
  if (!sweep_id) return std::nullopt;
  auto it = max_parallel_.find(*sweep_id);
  if (it == max_parallel_.end()) {
    const auto text = store_.SweepDefinitionText(*sweep_id);
    std::optional<int> mp;
    if (text) mp = SweepDefinition::FromJson(json::parse(*text)).max_parallel;
    if (max_parallel_.size() > 1000) max_parallel_.clear();
    it = max_parallel_.emplace(*sweep_id, mp).first;
  }
  return it->second;
}

}  // namespace cablessail::jobs
