// The job service: submission (validate → normalise → insert), reads, cancellation, and the
// worker pool that claims queued jobs with a lease and heartbeat and runs their kind.
// api/ calls only this; it knows nothing of HTTP.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "jobs/core/kind.hpp"
#include "jobs/core/work_budget.hpp"
#include "jobs/queue/executor.hpp"
#include "jobs/queue/metrics.hpp"
#include "jobs/store/store.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {

inline constexpr double kDefaultMaxSweepWork = 300;
inline constexpr long long kDefaultMaxQueuedChildren = 100000;

struct ServiceOptions {
  int workers = -1;       // -1: one per hardware thread; 0: accept only (another process runs jobs)
  double lease_s = 10.0;  // a worker that misses heartbeats this long has lost its job
  double heartbeat_s = 0.5;  // progress and cancellation are synced at this interval
  int max_attempts = 3;      // lost workers tolerated before a job fails as worker_lost
  int max_sweep_points = kDefaultMaxSweepPoints;
  // A sweep's work (its points' shares of the per-job work budget, jobs/core/work_budget.hpp):
  // the default admits a 100,000-point mission_check grid at default resolution (244).
  double max_sweep_work = kDefaultMaxSweepWork;
  // Sweep children of one project that may wait queued at once; past it a sweep is a 429.
  long long max_queued_children = kDefaultMaxQueuedChildren;
  WorkLimits work;              // --max-search-evaluations
  double max_timeout_s = 3600;  // caps each kind's default timeout
  std::string owner;            // lease owner name; default host:pid
  // A result larger than this fails its job once (reason result_too_large) instead of being
  // written: SQLite refuses rows past ~1 GB, and a row that cannot be written must not be rerun.
  std::size_t max_result_bytes = 64u << 20;
  // While the database cannot be written (disk full), a finished job's result is kept in memory
  // and its write retried at this interval; the heartbeat keeps the lease meanwhile.
  double store_retry_s = 1.0;
};

struct SubmitResult {
  JobRecord job;
  bool created = true;  // false: an Idempotency-Key replay
};

struct SweepSubmitResult {
  SweepRecord sweep;
  bool created = true;  // false: an Idempotency-Key replay
};

// A sweep's table: its definition (columns) and its rows.
struct SweepTableData {
  SweepDefinition definition;
  std::vector<SweepRow> rows;
};

// Process set-up for running jobs on several threads (call once, first thing in main). Workers
// allocate and free a result's buffers (tens of kB) per job, and glibc hands the freed top of each
// thread's arena back to the OS past 128 kB (madvise); on a VM every such return is a TLB
// shootdown across cores. Keeping up to 64 MiB per arena for reuse cut the CPU per mission_check
// child through the queue by about a quarter (bench_jobs_sweep, README).
void KeepFreedMemoryForReuse();

class JobService {
 public:
  JobService(Store& store, const KindRegistry& kinds, ServiceOptions options);
  ~JobService();

  // Requeues expired leases and starts the workers and the heartbeat.
  void Start();
  // Stops claiming; lets running jobs finish within `grace_s`, then asks them to stop and puts
  // them back in the queue (attempt not counted). Idempotent.
  void Stop(double grace_s);

  // Every call names who asks: the store scopes each query to the principal's projects, so a job
  // of another project is "not found" at every layer. (Sweeps take a Principal the same way.)
  std::variant<SubmitResult, Problem> Submit(const json& body,
                                             const std::optional<std::string>& idempotency_key,
                                             const Principal& who);
  std::optional<JobRecord> Get(const std::string& id, const Principal& who) {
    return store_.Get(id, who.scope());
  }
  std::vector<JobRecord> List(ListFilter filter, const Principal& who) {
    filter.scope = who.scope();
    return store_.List(filter);
  }
  std::optional<std::string> Result(const std::string& id, const Principal& who) {
    return store_.GetResult(id, who.scope());
  }
  // Where the result is (inline, or an artifact file GET streams); see Store::GetStoredResult.
  std::optional<StoredResult> ResultLocation(const std::string& id, const Principal& who) {
    return store_.GetStoredResult(id, who.scope());
  }
  const ResultArtifacts& artifacts() const { return store_.artifacts(); }
  std::string ResultText(StoredResult stored) const { return store_.ResultText(std::move(stored)); }
  CancelOutcome Cancel(const std::string& id, const Principal& who);
  PatchOutcome Update(const std::string& id, const JobPatch& patch,
                      std::optional<std::int64_t> if_version, const Principal& who) {
    return store_.Update(id, who.scope(), patch, if_version, who.owner_restriction(), who.user);
  }

  // Sweeps: validated and expanded whole before anything is stored; children are jobs. A sweep
  // and its children belong to the submitter's project; outside it a sweep is not found, and a
  // writer may cancel, retry or extend only the sweeps it created.
  std::variant<SweepSubmitResult, Problem> SubmitSweep(
      const json& body, const std::optional<std::string>& idempotency_key, const Principal& who);
  std::optional<SweepRecord> GetSweep(const std::string& id, const Principal& who) {
    return store_.GetSweep(id, who.scope());
  }
  std::vector<SweepRecord> ListSweeps(const ListFilter& f, const Principal& who) {
    return store_.ListSweeps(f, who.scope());
  }
  std::optional<SweepTableData> SweepTable(const std::string& id, const Principal& who);
  std::variant<SweepRecord, Problem> CancelSweep(const std::string& id, const Principal& who);
  std::variant<SweepRecord, Problem> RetrySweep(const std::string& id, const Principal& who);
  std::variant<SweepRecord, Problem> ExtendSweep(const std::string& id, const json& body,
                                                 const Principal& who);
  // How many children of a sweep can run at once here (workers, capped by max_parallel).
  int SweepParallelism(const SweepDefinition& d) const;

  const KindRegistry& kinds() const { return kinds_; }
  Metrics& metrics() { return metrics_; }
  Store& store() { return store_; }
  int worker_count() const { return static_cast<int>(workers_.size()); }

  // Executors besides the local pool (issue 15): before Start(). Requests go to `executor` by
  // `routing` or their own "executor" field; its rows are never claimed by the local workers.
  void AttachExecutor(std::unique_ptr<Executor> executor, ExecutorRouting routing);
  Executor* remote_executor() { return remote_.get(); }

 private:
  struct Running {
    std::atomic<double> progress{0.0};
    std::atomic<bool> cancel{false};
    std::mutex live_mutex;
    std::string live;  // latest RunContext::report, JSON text; "" until the kind reports
    // The heartbeat's own (under mutex_): what it last stored of the job, and when it (or the
    // claim, just before Register) last wrote the lease.
    double synced_progress = 0.0;
    std::string synced_live;
    std::chrono::steady_clock::time_point lease_written = std::chrono::steady_clock::now();
  };
  void WorkerLoop();
  // Sweep children reuse identical succeeded work: links it and collects its columns.
  void LinkReusable(const SweepDefinition& d, const std::string& project,
                    std::vector<NewSweepChild>& children);
  // Moves the specs out; reuse looks only in `project`.
  std::vector<NewSweepChild> ToNewChildren(PreparedSweep& prepared, const std::string& project);
  // --max-sweep-work and --max-queued-children on a sweep's new children (`work[i]` the share of
  // the per-job budget of children[i]; reused children cost nothing): a 422 or a 429 naming the
  // limit (jobs/queue/sweep_admission.cpp).
  static std::vector<double> ChildWork(const PreparedSweep& prepared);
  std::optional<Problem> AdmitSweepChildren(const std::vector<double>& work,
                                            const std::vector<NewSweepChild>& children,
                                            const std::string& project);
  // The sweep if `who` may change it: not found outside its project, 403 for another's sweep.
  std::variant<SweepRecord, Problem> SweepToChange(const std::string& id, const Principal& who);
  void SignalWork();
  void Signal(const std::string& executor);  // wakes whoever runs that executor's jobs
  // The collected columns of a sweep child's result (nullopt for plain jobs).
  std::optional<std::string> Collect(const JobRecord& job, const json& result);
  void HeartbeatLoop();
  // Adds job `id` to a heartbeat (its progress and live report); false when only its cancellation
  // needs checking (nothing changed and its lease is not due). Under mutex_.
  bool Heartbeats(const std::string& id, Running& r, std::chrono::steady_clock::time_point now,
                  std::map<std::string, double>& progress,
                  std::map<std::string, std::string>& live) const;
  struct Ended {
    Store::Finish finish;
    std::string project, kind, label;  // label: final state for metrics
    double seconds = 0.0;
    bool retrying = false;  // its write failed for want of space and is being retried
  };
  // The live report stored with a job's end (phase "done" once succeeded).
  static std::optional<std::string> FinalLive(Running& running, JobState state);
  // while_running(seconds since start) is called at each progress report.
  Ended RunJob(const JobRecord& job, const std::shared_ptr<Running>& running,
               const std::function<void(double)>& while_running = nullptr);
  // Registers a claimed job as running here (its lease renewed, its cancel seen). Under mutex_.
  std::shared_ptr<Running> Register(const JobRecord& job);
  // Runs the first of `ahead` (claimed, registered) and appends its end to `done`. As the last job
  // of a batch starts, the writer finishes the batch (`done`) and, for short jobs, claims the
  // next batch into `ahead` (the worker never waits for a commit).
  void RunAhead(std::vector<Ended>& done, std::deque<JobRecord>& ahead, double& last_run_s);
  // Jobs claimed ahead, held behind one that ran past kClaimAheadMaxRunSeconds: back to the queue
  // (their attempts not counted) for an idle worker; `held` is emptied once they are.
  void GiveBack(std::deque<JobRecord>& held);
  static std::vector<Store::Finish*> FinishesOf(std::vector<Ended>& ended);
  void ObserveFinished(const std::vector<Ended>& ended, const std::vector<bool>& finished);
  static void LogWriteError(const char* what, const std::exception_ptr& error);
  // After a batch's write failed with `error`: writes each of `ended` alone, with retries.
  void FinishEach(std::vector<Ended>& ended, const std::exception_ptr& error);
  // How many short jobs a worker claims at once: about kBatchSeconds of work (the first result
  // of a batch is written that much later), 1 for jobs that long or longer.
  static int BatchSize(double last_run_s);
  static constexpr double kBatchSeconds = 0.05;
  static constexpr int kMaxBatch = 256;
  // Writes `ended` after its finish failed with `error`, retrying as the worker loop does (given
  // up when the error can never succeed, or when the service aborts meanwhile).
  void FinishWithRetries(Ended& ended, std::exception_ptr error);
  // After a failed finish write: waits store_retry_s; false (and the job given up, its lease left
  // to expire) when the service is aborting meanwhile.
  bool WaitToRetry(Ended& ended);
  // A worker claims ahead only after a job shorter than this.
  static constexpr double kClaimAheadMaxRunSeconds = 0.5;
  // After a failed finish write: whether to keep `ended` and retry (false: give it up).
  bool KeepForRetry(Ended& ended, const std::exception& error);

  Store& store_;
  const KindRegistry& kinds_;
  ServiceOptions options_;
  Metrics metrics_;

  std::mutex mutex_;
  std::condition_variable wake_;  // new work or stopping
  std::condition_variable idle_;  // a running job finished
  std::map<std::string, std::shared_ptr<Running>> running_;
  bool claiming_ = true;                    // false once Stop() begins
  std::atomic<bool> abort_running_{false};  // grace period over: running jobs must stop
  bool stopped_ = false;
  std::uint64_t work_signals_ = 0;  // bumped when work may be waiting
  int claims_in_flight_ = 0;        // workers between "claim" and "registered as running"
  std::vector<std::thread> workers_;
  std::thread heartbeat_;
  std::unique_ptr<Executor> remote_;  // the Slurm executor, if configured
  ExecutorRouting routing_;
  engine::mission::MissionMemo mission_memo_;  // shared by the workers (bounded, thread-safe)
  std::mutex collect_mutex_;
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> collect_by_sweep_;
};

}  // namespace cablessail::jobs
