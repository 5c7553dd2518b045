// The Slurm executor: jobs marked executor = 'slurm' go out as Slurm work and come back as
// result files in a shared directory. A sweep's children go out as one job array with `chunk`
// children per array task (the scheduler starts jobs on a ~1 s tick, so one task per short
// child would be dominated by it); a plain job goes out as one batch job. Each task runs
// `cablessail run-chunk DIR TASK` (the same kind Run() as a local worker). One thread polls
// every `poll_s`: squeue for the state of what it submitted (by job name and comment), the
// result folders for finished children, which it checks (length + SHA-256) and ingests into the
// store — the store stays the source of truth, and a child is succeeded only with a valid result
// file. A task that left Slurm without a result requeues its children (attempt + 1, then failed
// worker_lost); cancel requests become scancel of the task within one poll. Slurm ids are
// stored with the rows, so a restarted service re-attaches instead of submitting again.
// All Slurm commands run as argv vectors with time limits (jobs/slurm/slurm_process.hpp).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "jobs/queue/executor.hpp"
#include "jobs/slurm/slurm_files.hpp"
#include "jobs/store/slurm_store.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

struct SlurmOptions {
  std::string partition;   // --partition (required)
  std::string shared_dir;  // seen by the service and every node (required)
  std::string account;     // --account, if the cluster needs one
  std::string time_limit;  // --time per task (Slurm's syntax, e.g. 30:00), if set
  int max_array = 1000;    // array tasks per sbatch at most (and per poll)
  int chunk = 10;          // sweep children per array task
  double poll_s = 0.5;
  // After an sbatch, poll this often until none of our tasks is PENDING (at most
  // fast_poll_window_s): a submission shows as running within ~0.1 s of Slurm starting it.
  double fast_poll_s = 0.1;
  double fast_poll_window_s = 5.0;
  int max_attempts = 3;
  double command_timeout_s = 30;  // for each sbatch/squeue/scancel
  std::string binary;             // the cablessail binary tasks run; default: this executable
  std::size_t max_result_bytes = 64u << 20;  // as the service's: a larger result fails the child
};

// Counters for /healthz-style reporting and the benchmark.
struct SlurmStats {
  std::atomic<std::int64_t> submissions{0}, children_submitted{0}, ingested{0}, rejected{0},
      requeued{0}, scancelled{0}, polls{0}, command_failures{0};
  std::atomic<double> bookkeeping_s{0.0};  // wall time ingesting and tracking children
  std::atomic<double> files_s{0.0};        // of which reading and checking result files
  std::atomic<double> store_s{0.0};        // of which the store's writes of finished children
};

class SlurmExecutor : public Executor {
 public:
  SlurmExecutor(Store& store, SlurmOptions options);
  ~SlurmExecutor() override;
  std::string name() const override { return "slurm"; }
  void Start() override;
  void Stop() override;
  void Wake() override;

  // One poll (what the thread does every poll_s); public for the benchmark.
  void Tick();
  const SlurmStats& stats() const { return stats_; }
  const SlurmOptions& options() const { return options_; }

 private:
  struct SlurmJob {
    std::string state, reason, comment;
  };
  // Our jobs' states by Slurm id ("123_4", "123"); nullopt when squeue failed.
  std::optional<std::map<std::string, SlurmJob>> Query();
  void Adopt(const std::map<std::string, SlurmJob>& jobs);
  void Track(const std::vector<SlurmLiveRow>& rows, const std::map<std::string, SlurmJob>& jobs);
  void Ingest(const std::vector<SlurmLiveRow>& rows, std::set<std::string>& ingested);
  void CancelTasks(const std::map<std::string, SlurmJob>& jobs);
  void SubmitQueued();
  bool SubmitClaim(const SlurmClaim& claim);
  std::optional<std::string> Collect(const std::optional<std::string>& sweep_id,
                                     const json& result);
  std::optional<int> MaxParallel(const std::optional<std::string>& sweep_id);
  void Loop();
  std::string Dir(const std::string& submission) const;

  Store& store_;
  SlurmOptions options_;
  SlurmStats stats_;
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> collect_;
  std::map<std::string, std::optional<int>> max_parallel_;
  std::set<std::string> rejected_;             // result files already reported invalid
  std::set<std::string> live_subs_;            // submissions with live children at the last poll
  std::map<std::string, SlurmJob> last_jobs_;  // the last squeue, for a prompt scancel
  // Poll every fast_poll_s until then (set by an sbatch; cleared when nothing is PENDING).
  std::chrono::steady_clock::time_point fast_poll_until_{};
  std::set<std::string> scancelled_;  // tasks already sent scancel
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false, woken_ = false;
  std::thread thread_;
};

}  // namespace cablessail::jobs
