// The SQLite job store. WAL mode, versioned migrations (PRAGMA user_version), busy_timeout.
// Writes go through one writer thread that commits queued operations together (group commit):
// every accepted job is durable before the caller hears 202, yet a burst of submissions costs one
// sync, not one each. Reads use a pool of read-only connections and never wait for the writer.
// No transaction is held while a job computes: claim, heartbeat and finish are short writes.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "jobs/sqlite.hpp"

namespace cablessail::jobs {

struct JobRecord {
  std::int64_t seq = 0;
  std::string id, kind, state;
  double progress = 0.0;
  std::string spec;  // canonical JSON text
  std::string spec_hash, engine_version;
  std::optional<std::string> name;
  std::string tags = "[]";  // JSON array text
  std::string created_at;
  std::optional<std::string> started_at, finished_at;
  int attempt = 0;
  std::optional<std::string> error;  // problem JSON text
  std::optional<std::string> lease_owner;
  double lease_expires_at = 0.0;
  bool cancel_requested = false;
  double timeout_s = 0.0;
  std::int64_t version = 0;  // bumped on every change: the ETag's source
};

struct NewJob {
  std::string kind, spec, spec_hash, engine_version;
  std::optional<std::string> name;
  std::vector<std::string> tags;
  double timeout_s = 0.0;
  std::optional<std::string> idempotency_key;
  std::string request_hash;
};

struct InsertOutcome {
  enum class Status { kCreated, kExisting, kKeyConflict } status;
  JobRecord job;
};

struct ListFilter {
  std::optional<std::string> state, kind, tag;
  int limit = 50;
  std::optional<std::int64_t> before_seq;  // cursor: only jobs older than this
};

enum class CancelOutcome { kCancelled, kRequested, kNotFound, kFinished };

struct StoreOptions {
  // "full" syncs the WAL on each group commit (survives power loss); "normal" survives a process
  // crash but not power loss.
  std::string synchronous = "full";
  int read_connections = 8;
  double checkpoint_interval_s = 0.5;
  // A PASSIVE checkpoint runs once the WAL holds this many frames (pages); when no write came for
  // `idle_checkpoint_s`, a TRUNCATE checkpoint empties the WAL file.
  int checkpoint_frames = 1000;
  double idle_checkpoint_s = 1.0;
  // After a checkpoint resets the WAL, SQLite truncates the file to this size.
  std::int64_t wal_size_limit_bytes = 4 << 20;
};

// What /metrics and /healthz show of the store.
struct StoreStats {
  std::int64_t wal_bytes = 0;
  std::uint64_t passive_checkpoints = 0, truncate_checkpoints = 0;
  bool disk_full = false;  // the last write failed for want of space (cleared by the next success)
};

class Store {
 public:
  explicit Store(std::string path, StoreOptions options = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version() const { return schema_version_; }
  StoreStats Stats() const;
  bool disk_full() const { return disk_full_; }

  InsertOutcome Insert(const NewJob& job);
  std::optional<JobRecord> Get(const std::string& id);
  std::vector<JobRecord> List(const ListFilter& filter);
  std::optional<std::string> GetResult(const std::string& id);
  std::map<std::string, std::int64_t> CountByState();

  // Worker side. Claims the oldest queued job for `owner` with a lease.
  std::optional<JobRecord> ClaimNext(const std::string& owner, double lease_s);
  // Renews the leases of `ids` held by owner, storing their progress; returns the ids whose
  // cancellation was requested (by any process sharing the database).
  std::vector<std::string> Heartbeat(const std::string& owner,
                                     const std::map<std::string, double>& progress, double lease_s);
  // How a worker ends a job: state succeeded (with result), failed (with error), cancelled, or
  // queued (requeued on shutdown, the attempt not counted).
  struct Finish {
    std::string id, state;
    std::optional<std::string> result, error;
  };
  struct FinishOutcome {
    bool finished = false;  // false: the lease was lost, someone else owns the job now
    std::optional<JobRecord> next;
  };
  // Finishes `finish` (if given) and claims the next queued job (if `claim`), in one transaction:
  // a busy worker costs one commit per job, not two.
  FinishOutcome FinishAndClaim(const Finish* finish, const std::string& owner, double lease_s,
                               bool claim);
  // Each finisher writes only if `owner` still holds the lease; false if it was lost.
  bool Complete(const std::string& id, const std::string& owner, const std::string& result);
  bool Fail(const std::string& id, const std::string& owner, const std::string& problem);
  bool FinishCancelled(const std::string& id, const std::string& owner);
  // Back to queued without counting a failed attempt (graceful shutdown).
  bool Requeue(const std::string& id, const std::string& owner);

  CancelOutcome RequestCancel(const std::string& id);
  // Jobs whose lease expired go back to queued, or fail as worker_lost after max_attempts.
  // Returns how many were requeued and failed.
  std::pair<int, int> RecoverExpired(int max_attempts);

 private:
  using WriteOp = std::function<void(Connection&)>;
  void Write(WriteOp op);
  void WriterLoop();
  template <typename F>
  auto Read(F&& f);
  void Migrate(Connection& db);

  std::string path_;
  StoreOptions options_;
  int schema_version_ = 0;

  std::unique_ptr<Connection> writer_db_;
  std::mutex write_mutex_;
  std::condition_variable write_cv_;
  struct PendingWrite {
    WriteOp op;
    std::promise<void> done;
  };
  std::deque<PendingWrite> pending_;
  bool stopping_ = false;
  std::thread writer_;

  // Checkpoints run here, not in the writer's commits (wal_autocheckpoint is off), so a burst of
  // submissions never waits for the WAL to be copied back into the database.
  void CheckpointLoop();
  // PASSIVE past half the frame threshold (the writer finishes the job at the threshold);
  // TRUNCATE (true when done) once writes have paused.
  void CheckpointPassive();
  bool CheckpointTruncate();
  std::atomic<int> wal_frames_{0};
  std::unique_ptr<Connection> checkpoint_db_;
  std::atomic<std::uint64_t> commits_{0};  // commits that wrote WAL frames
  std::atomic<std::uint64_t> passive_checkpoints_{0}, truncate_checkpoints_{0};
  std::atomic<bool> disk_full_{false};
  std::condition_variable checkpoint_cv_;
  std::thread checkpointer_;

  std::mutex read_mutex_;
  std::condition_variable read_cv_;
  std::vector<std::unique_ptr<Connection>> idle_readers_;
};

// SQLite's online backup of the database at `db_path` into `to_path` (a consistent snapshot, taken
// while a server may be writing). Throws SqliteError.
void BackupDatabase(const std::string& db_path, const std::string& to_path);

// Wall-clock helpers shared by the store and the service.
double UnixNow();
std::string Rfc3339Now();
std::string NewJobId();

}  // namespace cablessail::jobs
