// The job service: submission (validate → normalise → insert), reads, cancellation, and the
// worker pool that claims queued jobs with a lease and heartbeat and runs their kind.
// api/ calls only this; it knows nothing of HTTP.
#pragma once

#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "jobs/kind.hpp"
#include "jobs/metrics.hpp"
#include "jobs/store.hpp"

namespace cablessail::jobs {

struct ServiceOptions {
  int workers = -1;       // -1: one per hardware thread; 0: accept only (another process runs jobs)
  double lease_s = 10.0;  // a worker that misses heartbeats this long has lost its job
  double heartbeat_s = 0.5;     // progress and cancellation are synced at this interval
  int max_attempts = 3;         // lost workers tolerated before a job fails as worker_lost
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

// The job resource as the API shows it (without the result).
json JobToJson(const JobRecord& job);
// The same, serialised, with the stored canonical spec text spliced in rather than parsed and
// dumped again (the hot path of GET /v1/jobs/{id} and of listings).
std::string JobJsonText(const JobRecord& job);

class JobService {
 public:
  JobService(Store& store, const KindRegistry& kinds, ServiceOptions options);
  ~JobService();

  // Requeues expired leases and starts the workers and the heartbeat.
  void Start();
  // Stops claiming; lets running jobs finish within `grace_s`, then asks them to stop and puts
  // them back in the queue (attempt not counted). Idempotent.
  void Stop(double grace_s);

  std::variant<SubmitResult, Problem> Submit(const json& body,
                                             const std::optional<std::string>& idempotency_key);
  std::optional<JobRecord> Get(const std::string& id) { return store_.Get(id); }
  std::vector<JobRecord> List(const ListFilter& filter) { return store_.List(filter); }
  std::optional<std::string> Result(const std::string& id) { return store_.GetResult(id); }
  CancelOutcome Cancel(const std::string& id);

  const KindRegistry& kinds() const { return kinds_; }
  Metrics& metrics() { return metrics_; }
  Store& store() { return store_; }
  int worker_count() const { return static_cast<int>(workers_.size()); }

 private:
  struct Running {
    std::atomic<double> progress{0.0};
    std::atomic<bool> cancel{false};
  };
  void WorkerLoop();
  void HeartbeatLoop();
  struct Ended {
    Store::Finish finish;
    std::string kind, label;  // label: final state for metrics
    double seconds = 0.0;
    bool retrying = false;  // its write failed for want of space and is being retried
  };
  Ended RunJob(const JobRecord& job, const std::shared_ptr<Running>& running);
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
};

}  // namespace cablessail::jobs
