// The SQLite job store. WAL mode, versioned migrations (PRAGMA user_version), busy_timeout.
// Writes go through one writer thread that commits queued operations together (group commit):
// every accepted job is durable before the caller hears 202, yet a burst of submissions costs one
// sync, not one each. Reads use a pool of read-only connections and never wait for the writer.
// No transaction is held while a job computes: claim, heartbeat and finish are short writes.
//
// `Store` is a facade: each method picks a connection (a reader, or a write of the right
// durability) and calls the part that holds the SQL — migrations.cpp, writer.cpp (group commit)
// with checkpointer.cpp, queue.cpp (submit, claim, heartbeat, finish, cancel, lease reaping),
// search.cpp, edits.cpp (PATCH, purge), tokens.cpp (tokens and audit), sweep_store.cpp. Their
// headers are internal to jobs/store/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "jobs/core/job_state.hpp"
#include "jobs/core/principal.hpp"
#include "jobs/store/result_artifacts.hpp"
#include "jobs/store/sqlite.hpp"
#include "jobs/store/sweep_progress.hpp"

namespace cablessail::jobs {

class Writer;
class Checkpointer;
class ReaderPool;

struct JobRecord {
  std::int64_t seq = 0;
  std::string id, kind;
  JobState state = JobState::kQueued;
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
  std::int64_t version = 0;         // bumped on every change: the ETag's source
  std::optional<std::string> live;  // {"phase", ...live numbers} JSON text while it ran
  std::string project = "default", created_by = "local";
  std::optional<std::string> note;
  // Sweep children: the sweep, the point's index; reused_from: the job whose result this one
  // links to instead of recomputing it (same spec_hash and engine version).
  std::optional<std::string> sweep_id;
  int sweep_index = -1;
  std::optional<std::string> reused_from;
  std::string executor = "local";  // local | slurm (jobs/queue/executor.hpp)
  std::optional<std::string> slurm_job_id;
};

struct NewJob {
  std::string kind, spec, spec_hash, engine_version;
  std::optional<std::string> name;
  std::vector<std::string> tags;
  double timeout_s = 0.0;
  std::optional<std::string> idempotency_key;
  std::string request_hash;
  std::string project = "default", created_by = "local";
  std::string executor = "local";
};

struct InsertOutcome {
  enum class Status { kCreated, kExisting, kKeyConflict } status;
  JobRecord job;
};

// A typed filter on a JSON field of the spec or the result: json_extract(<doc>, path) <op> value.
struct FieldFilter {
  bool on_result = false;
  std::string path;  // SQLite JSON path ("$.a.b[0]"), bound as a parameter
  // The result pointer ("/a/b") when every segment is an object key the result_numbers index
  // holds; then a numeric filter reads the index instead of parsing results.
  std::string index_pointer;
  std::string op;                                           // = != < <= > >=
  std::variant<std::monostate, double, std::string> value;  // monostate: JSON null
};

// An object key the result_numbers index holds ([A-Za-z_][A-Za-z0-9_]*): numeric leaves reached
// through such keys only are indexed, and filters and order_by use the index for such pointers.
bool IsIndexableKey(std::string_view key);

struct ListFilter {
  Scope scope;
  std::optional<JobState> state;
  std::optional<std::string> kind, name_contains, created_by, project, spec_hash, sweep;
  std::vector<std::string> tags;  // all must match
  // RFC 3339 bounds in the store's own format (YYYY-MM-DDTHH:MM:SS.mmmZ), inclusive.
  std::optional<std::string> created_from, created_to, finished_from, finished_to;
  std::vector<FieldFilter> where;
  // Order: "" newest first (seq; keyset cursor), else a time column or a result path.
  std::string order_column;  // created_at | started_at | finished_at | "" (result path below)
  std::optional<std::string> order_result_path;
  // The same as a result_numbers pointer when it is indexable (object keys only): the page is
  // then read in value order from the index (numbers first, then the other jobs).
  std::string order_index_pointer;
  bool descending = true;
  int limit = 50;
  std::optional<std::int64_t> before_seq;  // keyset cursor for the default order
  std::int64_t offset = 0;                 // other orders page by offset
};

enum class CancelOutcome { kCancelled, kRequested, kNotFound, kFinished, kForbidden };

// PATCH /v1/jobs/{id}: only these may change; spec and result are immutable.
struct JobPatch {
  std::optional<std::optional<std::string>> name, note;  // outer: present; inner nullopt: clear
  std::optional<std::vector<std::string>> tags;
};
struct PatchOutcome {
  enum class Status { kUpdated, kNotFound, kForbidden, kPreconditionFailed } status;
  std::optional<JobRecord> job;
};

struct AuditEntry {
  std::int64_t seq = 0;
  std::string at, actor, project, action, target, detail;
};

struct PurgeOptions {
  std::string finished_before;  // RFC 3339 in the store's format
  bool keep_tagged = false;
  Scope scope;
  bool dry_run = false;
  std::string actor = "cli";
};

struct NewSweepChild {
  int index = 0;
  std::string point;  // JSON array text of the axis values
  std::string spec, spec_hash;
  // Reuse: the succeeded job whose result this child links to, and its collected columns.
  std::optional<std::string> reused_from, collected;
};

struct NewSweep {
  std::string kind, definition, engine_version;           // definition: SweepDefinition JSON text
  std::string project = "default", created_by = "local";  // the sweep's and its children's
  std::optional<std::string> name;
  std::vector<std::string> tags;
  std::optional<int> max_parallel;
  int points = 0;
  double timeout_s = 0.0;
  std::optional<std::string> idempotency_key;
  std::string request_hash;
  std::vector<NewSweepChild> children;
  std::string executor = "local";  // the children's
};

using SweepCounts = SweepProgress;

struct SweepRecord {
  std::int64_t seq = 0;
  std::string id, kind, definition, created_at;
  std::optional<std::string> name;
  std::string tags = "[]";
  int points = 0;
  bool cancel_requested = false;
  std::string project = "default", created_by = "local";
  SweepCounts counts;
};

struct SweepInsertOutcome {
  enum class Status { kCreated, kExisting, kKeyConflict } status;
  std::optional<SweepRecord> sweep;
};

struct SweepTableRow {
  int index = 0;
  std::string point;
  JobState state = JobState::kQueued;
  std::string job_id;
  std::optional<std::string> collected, reason;
};

struct ReusableResult {
  std::string job_id, result;
};

// A stored result: inline text, or the artifact file that holds it
// (jobs/store/result_artifacts.hpp).
struct StoredResult {
  std::string text;  // the result (empty when `artifact` holds it)
  std::optional<ArtifactRef> artifact;
};

struct StoreOptions {
  // "full" syncs the WAL on each group commit (survives power loss); "normal" survives a process
  // crash but not power loss.
  std::string synchronous = "full";
  int read_connections = 8;
  std::int64_t reader_mmap_bytes = 256ll << 20;  // address space only; pages are the OS cache's
  double checkpoint_interval_s = 0.5;
  // A PASSIVE checkpoint runs once the WAL holds this many frames (pages); when no write came for
  // `idle_checkpoint_s`, a TRUNCATE checkpoint empties the WAL file.
  int checkpoint_frames = 1000;
  double idle_checkpoint_s = 1.0;
  // After a checkpoint resets the WAL, SQLite truncates the file to this size.
  std::int64_t wal_size_limit_bytes = 4 << 20;
  // A result larger than this is kept in an artifact file beside the database, not in its row.
  std::size_t result_inline_bytes = 1u << 20;
  // Once a write failed for want of space the disk counts as full (/healthz, /metrics) until a
  // durable write succeeds or this much space is free again on the database's file system.
  std::int64_t disk_free_bytes = 16ll << 20;
};

// What /metrics and /healthz show of the store.
struct StoreStats {
  std::int64_t wal_bytes = 0;
  std::uint64_t passive_checkpoints = 0, truncate_checkpoints = 0;
  // Commits that wrote to the WAL, by synchronous mode: FULL (fsynced before acknowledging) and
  // NORMAL (batches of workers' claims, heartbeats and finishes only).
  std::uint64_t full_commits = 0, normal_commits = 0;
  // A write failed for want of space, and since then no durable write has succeeded nor has
  // StoreOptions::disk_free_bytes come free.
  bool disk_full = false;
};

class Store {
 public:
  explicit Store(std::string path, StoreOptions options = {});
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  int schema_version() const { return schema_version_; }
  // The version this build migrates every database to (the number of migrations).
  static int LatestSchemaVersion();
  StoreStats Stats() const;
  bool disk_full() const;

  InsertOutcome Insert(const NewJob& job);
  std::optional<JobRecord> Get(const std::string& id, const Scope& scope);
  // Throws SqliteError on a filter SQLite rejects (the API has validated it first).
  std::vector<JobRecord> List(const ListFilter& filter);
  // The result's text, read from its artifact file when it has one. Throws SqliteError when the
  // row names an artifact that is missing or damaged.
  std::optional<std::string> GetResult(const std::string& id, const Scope& scope);
  // Where the result is, without reading an artifact (GET streams it from its file).
  std::optional<StoredResult> GetStoredResult(const std::string& id, const Scope& scope);
  const ResultArtifacts& artifacts() const { return artifacts_; }
  // The text of a result GetStoredResult found (reads and checks its artifact; throws SqliteError
  // when the file is missing or damaged).
  std::string ResultText(StoredResult stored) const;
  // owner: when set, only a job created by that user may change (else kForbidden).
  PatchOutcome Update(const std::string& id, const Scope& scope, const JobPatch& patch,
                      std::optional<std::int64_t> if_version,
                      const std::optional<std::string>& owner, const std::string& actor);
  // Deletes finished jobs (and their results) finished before the cutoff; returns their ids.
  std::vector<std::string> Purge(const PurgeOptions& options);

  // Tokens: only hashes are stored. Revoke returns false for an unknown id.
  void CreateToken(const TokenRecord& token, const std::string& actor);
  std::vector<TokenRecord> ListTokens(const Scope& scope);
  bool RevokeToken(const std::string& id, const Scope& scope, const std::string& actor);
  std::optional<TokenRecord> FindToken(const std::string& hash);

  // The audit trail, newest first.
  void Audit(const AuditEntry& entry);
  std::vector<AuditEntry> ListAudit(const Scope& scope, int limit,
                                    std::optional<std::int64_t> before_seq);
  // Jobs by state in `scope` (every state, those with none at 0).
  std::map<std::string, std::int64_t> CountByState(const Scope& scope = Scope::All());

  // Worker side. Claims the oldest queued job for `owner` with a lease.
  std::optional<JobRecord> ClaimNext(const std::string& owner, double lease_s);
  // Renews the leases of `ids` held by owner, storing their progress; returns the ids whose
  // cancellation was requested (by any process sharing the database).
  // `live` (optional): each job's latest live-progress JSON text, stored beside its progress.
  // Jobs in `check_only` (of `progress`) are only checked for cancellation: their lease, progress
  // and live report are left as they are (the service renews a lease only once it is due).
  std::vector<std::string> Heartbeat(const std::string& owner,
                                     const std::map<std::string, double>& progress, double lease_s,
                                     const std::map<std::string, std::string>& live = {},
                                     const std::set<std::string>& check_only = {});
  // How a worker ends a job: state succeeded (with result), failed (with error), cancelled, or
  // queued (requeued on shutdown, the attempt not counted).
  // A result's numeric leaves reached through object keys, by JSON pointer (result_numbers).
  using ResultNumbers = std::vector<std::pair<std::string, double>>;
  struct Finish {
    std::string id;
    JobState state = JobState::kFailed;
    std::optional<std::string> result, error;
    std::optional<std::string> collected;  // sweep children: the collected columns (JSON array)
    // Of `result`, taken by the worker from the document it dumped (else the store parses it).
    std::optional<ResultNumbers> numbers;
    // Set by StageResult: the artifact file that holds the result (`result` is then empty).
    std::optional<ArtifactRef> artifact;
    // The job's last live report, final (phase "done" once succeeded): stored with the end, since
    // a heartbeat may not have carried the kind's latest report before a short job finished.
    std::optional<std::string> live;
  };
  struct FinishOutcome {
    bool finished = false;  // false: the lease was lost, someone else owns the job now
    std::optional<JobRecord> next;
  };
  // Finishes `finish` (if given) and claims the next queued job (if `claim`), in one transaction:
  // a busy worker costs one commit per job, not two. Stages the result first (StageResult), so a
  // finish retried after a failed write does not write its artifact again.
  FinishOutcome FinishAndClaim(Finish* finish, const std::string& owner, double lease_s,
                               bool claim);
  // A worker's group commit: finishes every one of `finishes` and claims up to `max_claims` jobs,
  // oldest first, in one write (one transaction), so K short jobs cost one commit, not K. Each
  // finish applies only if `owner` still holds that job's lease. Nothing is acknowledged before
  // the commit: a crash before it leaves the jobs running until their leases expire and they are
  // rerun, and a finish whose lease was lost writes nothing. The write is queued and Get() waits
  // for it; the finishes must live until then. min_claimable: 0 claims nothing, 1 claims jobs if
  // any is queued, n > 1 only while at least n are, and then at most one n-th of those queued
  // (a worker claiming ahead leaves enough for the idle ones). `on_claim` runs on the writer's
  // thread as soon as each job is claimed (before the commit), so the caller can renew its lease
  // while it still runs another job; it must not call the store.
  struct BatchOutcome {
    std::vector<bool> finished;   // per finish: false if its lease was lost
    std::vector<JobRecord> next;  // claimed, oldest first
  };
  class PendingBatch {
   public:
    BatchOutcome Get();  // rethrows the write's error (no finish of the batch was written)
    // After Get() threw: the jobs on_claim was told of, whose claims did not commit.
    const std::vector<JobRecord>& claimed() const { return out_->next; }

   private:
    friend class Store;
    Store* store_ = nullptr;
    std::vector<Finish*> finishes_;
    std::shared_ptr<BatchOutcome> out_;
    std::future<void> done_;
  };
  PendingBatch FinishAndClaimBatchAsync(std::vector<Finish*> finishes, const std::string& owner,
                                        double lease_s, int max_claims, int min_claimable,
                                        std::function<void(const JobRecord&)> on_claim = nullptr);
  // The batch of one finish and at most one claim.
  class PendingFinish {
   public:
    FinishOutcome Get();  // rethrows the write's error
    // After Get() threw: the job on_claim was told of, whose claim did not commit, if any.
    std::optional<JobRecord> claimed() const;

   private:
    friend class Store;
    PendingBatch batch_;
    bool has_finish_ = false;
  };
  PendingFinish FinishAndClaimAsync(Finish* finish, const std::string& owner, double lease_s,
                                    int min_claimable,
                                    std::function<void(const JobRecord&)> on_claim = nullptr);
  // A result over `result_inline_bytes` is written to its artifact file (throws SqliteError as a
  // failed write does: SQLITE_FULL when the disk is full), and `finish` then names the file.
  // Call before FinishIn; FinishAndClaim does.
  void StageResult(Finish& finish);
  // Removes the artifact of a finish that was not committed (its lease was lost).
  void DiscardStaged(const Finish& finish);
  static ResultNumbers NumbersOf(const nlohmann::json& result);
  // Each finisher writes only if `owner` still holds the lease; false if it was lost.
  bool Complete(const std::string& id, const std::string& owner, const std::string& result);
  bool Fail(const std::string& id, const std::string& owner, const std::string& problem);
  bool FinishCancelled(const std::string& id, const std::string& owner);
  // Back to queued without counting a failed attempt (graceful shutdown).
  bool Requeue(const std::string& id, const std::string& owner);

  CancelOutcome RequestCancel(const std::string& id, const Scope& scope,
                              const std::optional<std::string>& owner, const std::string& actor);

  // Sweeps (jobs/store/sweep_store.cpp). A sweep row holds its definition; its points are ordinary
  // jobs.
  SweepInsertOutcome InsertSweep(const NewSweep& sweep);
  // Appends `more.children` to a sweep whose point count is still `expected_points` (false: it
  // changed meanwhile), storing its new definition and point count.
  bool ExtendSweep(const std::string& id, int expected_points, const NewSweep& more);
  // Sweeps outside `scope` are not found (as jobs are).
  std::optional<SweepRecord> GetSweep(const std::string& id, const Scope& scope);
  // Only the definition JSON text (what a worker needs to collect a child's columns).
  std::optional<std::string> SweepDefinitionText(const std::string& id);
  std::vector<SweepRecord> ListSweeps(const ListFilter& filter, const Scope& scope);
  std::vector<SweepTableRow> SweepTable(const std::string& id);
  // Queued children → cancelled, running ones asked to stop (their ids returned).
  std::vector<std::string> CancelSweep(const std::string& id);
  // Failed and cancelled children → queued (attempts reset); returns how many.
  int RetrySweep(const std::string& id);
  // The latest succeeded job with this hash and engine version (a reusable result), if any.
  // (in `project` only: a result is never linked across projects)
  std::optional<ReusableResult> FindReusable(const std::string& spec_hash,
                                             const std::string& engine_version,
                                             const std::string& project);
  // Sweep children of `project` waiting queued (the --max-queued-children admission check).
  std::int64_t QueuedSweepChildren(const std::string& project);
  // Jobs whose lease expired go back to queued, or fail as worker_lost after max_attempts.
  // Returns how many were requeued and failed.
  std::pair<int, int> RecoverExpired(int max_attempts);

  // For an executor that keeps its bookkeeping in this database (jobs/store/slurm_store.cpp): a
  // write through the group-committing writer, a read on a WAL snapshot.
  void WriteWith(const std::function<void(Connection&)>& op) { Write(op); }
  template <typename F>
  auto ReadWith(F&& f) {
    return Read(std::forward<F>(f));
  }

 private:
  // A connection borrowed from the reader pool for the length of one read.
  class Reader {
   public:
    explicit Reader(ReaderPool& pool);
    ~Reader();
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    Connection& db() { return *db_; }

   private:
    ReaderPool& pool_;
    std::unique_ptr<Connection> db_;
  };
  template <typename F>
  auto Read(F&& f) {
    Reader reader(*readers_);
    return f(reader.db());
  }
  // A durable write (the queue's own writes, in store.cpp, choose their durability).
  void Write(const std::function<void(Connection&)>& op);
  // At open: artifact files no results row names (a crash between writing one and committing).
  void RemoveOrphanArtifacts();

  std::string path_;
  StoreOptions options_;
  ResultArtifacts artifacts_;
  int schema_version_ = 0;
  // The parts (jobs/store/writer.hpp, checkpointer.hpp, reader_pool.hpp); their SQL is in
  // migrations, queue, search, edits, tokens and sweep_store.cpp.
  std::unique_ptr<Writer> writer_;
  std::unique_ptr<Checkpointer> checkpointer_;
  std::unique_ptr<ReaderPool> readers_;
};

// SQLite's online backup of the database at `db_path` into `to_path` (a consistent snapshot, taken
// while a server may be writing). Throws SqliteError.
// The result artifacts its rows name are copied into the copy's own folder (`<to>.results/`);
// returns how many.
int BackupDatabase(const std::string& db_path, const std::string& to_path);

// Wall-clock helpers shared by the store and the service.
double UnixNow();
std::string Rfc3339Now();
std::string NewJobId();
// A time-ordered id with a one-letter prefix ('j' jobs, 's' sweeps).
std::string NewId(char prefix);

}  // namespace cablessail::jobs
