#include "jobs/store/store.hpp"

#include "jobs/store/sql_query.hpp"
#include "jobs/store/store_rows.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <ctime>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <tuple>

namespace cablessail::jobs {
namespace {

// Each entry moves the schema one version up; never edit a shipped entry, append a new one.
const char* const kMigrations[] = {
    R"SQL(
CREATE TABLE jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('queued','running','succeeded','failed','cancelled')),
  progress REAL NOT NULL DEFAULT 0,
  spec TEXT NOT NULL,
  spec_hash TEXT NOT NULL,
  engine_version TEXT NOT NULL,
  name TEXT,
  tags TEXT NOT NULL DEFAULT '[]',
  created_at TEXT NOT NULL,
  started_at TEXT,
  finished_at TEXT,
  attempt INTEGER NOT NULL DEFAULT 0,
  error TEXT,
  lease_owner TEXT,
  lease_expires_at REAL NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  timeout_s REAL NOT NULL,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT,
  version INTEGER NOT NULL DEFAULT 1
);
CREATE INDEX jobs_by_state ON jobs(state, seq);
CREATE INDEX jobs_by_kind ON jobs(kind, seq);
CREATE TABLE job_tags (
  tag TEXT NOT NULL,
  job_seq INTEGER NOT NULL REFERENCES jobs(seq),
  PRIMARY KEY (tag, job_seq)
) WITHOUT ROWID;
CREATE TABLE results (
  job_seq INTEGER PRIMARY KEY REFERENCES jobs(seq),
  result TEXT NOT NULL
);
)SQL",
    // 2: sweeps. A sweep row keeps its definition; its points are ordinary jobs that name it.
    R"SQL(
CREATE TABLE sweeps (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  name TEXT,
  tags TEXT NOT NULL DEFAULT '[]',
  definition TEXT NOT NULL,
  points INTEGER NOT NULL,
  max_parallel INTEGER,
  created_at TEXT NOT NULL,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT,
  version INTEGER NOT NULL DEFAULT 1
);
CREATE TABLE sweep_tags (
  tag TEXT NOT NULL,
  sweep_seq INTEGER NOT NULL REFERENCES sweeps(seq),
  PRIMARY KEY (tag, sweep_seq)
) WITHOUT ROWID;
ALTER TABLE jobs ADD COLUMN sweep_id TEXT;
ALTER TABLE jobs ADD COLUMN sweep_index INTEGER;
ALTER TABLE jobs ADD COLUMN sweep_point TEXT;
ALTER TABLE jobs ADD COLUMN collected TEXT;
ALTER TABLE jobs ADD COLUMN reused_from TEXT;
CREATE UNIQUE INDEX jobs_by_sweep ON jobs(sweep_id, sweep_index) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_by_sweep_state ON jobs(sweep_id, state) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_succeeded_by_hash ON jobs(spec_hash, engine_version) WHERE state = 'succeeded';
)SQL",
    // 3: live progress of a running job: {"phase": ..., kind-specific numbers}, JSON text.
    "ALTER TABLE jobs ADD COLUMN live TEXT;",
    // 4: team server (issue 11): every job belongs to a project and records who created it; API
    // tokens (hashes only) and an audit trail.
    R"SQL(
ALTER TABLE jobs ADD COLUMN project TEXT NOT NULL DEFAULT 'default';
ALTER TABLE jobs ADD COLUMN created_by TEXT NOT NULL DEFAULT 'local';
ALTER TABLE jobs ADD COLUMN note TEXT;
CREATE INDEX jobs_by_project ON jobs(project, seq);
CREATE INDEX jobs_by_creator ON jobs(created_by, seq);
CREATE INDEX jobs_by_spec_hash ON jobs(spec_hash, seq);
CREATE TABLE tokens (
  id TEXT PRIMARY KEY,
  hash TEXT NOT NULL UNIQUE,
  user TEXT NOT NULL,
  project TEXT NOT NULL,
  role TEXT NOT NULL CHECK (role IN ('reader','writer','admin')),
  created_at TEXT NOT NULL,
  revoked_at TEXT
);
CREATE TABLE audit (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  at TEXT NOT NULL,
  actor TEXT NOT NULL,
  project TEXT NOT NULL,
  action TEXT NOT NULL,
  target TEXT NOT NULL,
  detail TEXT NOT NULL DEFAULT ''
);
CREATE INDEX audit_by_project ON audit(project, seq);
-- Numeric (and boolean as 1/0) result leaves reached through object keys only, by JSON pointer:
-- the index behind typed result filters (where=/result/x<90) so they need not parse every result.
CREATE TABLE result_numbers (
  pointer TEXT NOT NULL,
  value REAL NOT NULL,
  job_seq INTEGER NOT NULL REFERENCES jobs(seq),
  PRIMARY KEY (pointer, value, job_seq)
) WITHOUT ROWID;
CREATE INDEX result_numbers_by_job ON result_numbers(job_seq);
INSERT OR IGNORE INTO result_numbers (pointer, value, job_seq)
  SELECT '/' || replace(replace(substr(t.fullkey, 3), '"', ''), '.', '/'),
         CASE t.type WHEN 'true' THEN 1 WHEN 'false' THEN 0 ELSE t.value END, r.job_seq
  FROM results r, json_tree(r.result) t
  WHERE t.type IN ('integer', 'real', 'true', 'false') AND t.fullkey GLOB '$.[A-Za-z_"]*'
    AND NOT t.fullkey GLOB '*[^A-Za-z0-9_."$]*';
)SQL",
    // 5: sweeps belong to a project and record who created them, like jobs.
    R"SQL(
ALTER TABLE sweeps ADD COLUMN project TEXT NOT NULL DEFAULT 'default';
ALTER TABLE sweeps ADD COLUMN created_by TEXT NOT NULL DEFAULT 'local';
CREATE INDEX sweeps_by_project ON sweeps(project, seq);
)SQL",
    // 6: keys are stored scoped by project and creator since 4 (ScopedKey); keys written before
    // it are scoped as their rows' owner, so an old client's retry still replays its job.
    R"SQL(
UPDATE jobs SET idempotency_key = project || char(10) || created_by || char(10) || idempotency_key
 WHERE idempotency_key IS NOT NULL AND instr(idempotency_key, char(10)) = 0;
)SQL",
    // 7: a sweep's counts (GET /v1/sweeps/{id}, polled by scripts and the dashboard) come from
    // this index alone, without reading each child's row (spec and all).
    R"SQL(
DROP INDEX jobs_by_sweep_state;
CREATE INDEX jobs_by_sweep_state ON jobs(sweep_id, state, progress, reused_from, started_at,
  finished_at) WHERE sweep_id IS NOT NULL;
)SQL",
    // 8: executors (issue 15). Which executor runs a job (local workers claim only 'local'
    // rows); for Slurm the folder of its spec/result files under the shared directory and its
    // Slurm id ("<array job>_<task>", or "<job>" for a single batch job), so a restart
    // re-attaches to what it had submitted instead of submitting it again.
    R"SQL(
ALTER TABLE jobs ADD COLUMN executor TEXT NOT NULL DEFAULT 'local';
ALTER TABLE jobs ADD COLUMN slurm_submission TEXT;
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
CREATE INDEX jobs_by_executor ON jobs(executor, state, seq) WHERE executor <> 'local';
CREATE INDEX jobs_by_slurm_submission ON jobs(slurm_submission) WHERE slurm_submission IS NOT NULL;
CREATE INDEX jobs_by_slurm_job_id ON jobs(slurm_job_id) WHERE slurm_job_id IS NOT NULL;
)SQL",
    // 9: result artifacts (issue 13). A result over --result-inline-bytes lives in a file beside
    // the database; its row keeps '{}' as `result` and names the file, its size and SHA-256.
    R"SQL(
ALTER TABLE results ADD COLUMN artifact TEXT;
ALTER TABLE results ADD COLUMN artifact_bytes INTEGER;
ALTER TABLE results ADD COLUMN artifact_sha256 TEXT;
)SQL",
};

}  // namespace

const char* const kJobColumns =
    "seq, id, kind, state, progress, spec, spec_hash, engine_version, name, tags, created_at, "
    "started_at, finished_at, attempt, error, lease_owner, lease_expires_at, cancel_requested, "
    "timeout_s, version, sweep_id, sweep_index, reused_from, live, project, created_by, note, "
    "executor, slurm_job_id";

bool IsIndexableKey(std::string_view key) {
  if (key.empty() || std::isdigit(static_cast<unsigned char>(key[0]))) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

JobState StoredState(const std::string& text) {
  if (const auto state = ParseState(text)) return *state;
  throw std::runtime_error("the database holds a job in an unknown state '" + text + "'");
}

StoredResult StoredResultOf(const Statement& s, int first) {
  StoredResult stored;
  if (s.IsNull(first + 1)) {
    stored.text = s.Text(first);
  } else {
    stored.artifact = ArtifactRef{s.Text(first + 1), s.Text(first + 3), s.Int(first + 2)};
  }
  return stored;
}

JobRecord ReadJob(const Statement& s) {
  JobRecord r;
  r.seq = s.Int(0);
  r.id = s.Text(1);
  r.kind = s.Text(2);
  r.state = StoredState(s.Text(3));
  r.progress = s.Real(4);
  r.spec = s.Text(5);
  r.spec_hash = s.Text(6);
  r.engine_version = s.Text(7);
  r.name = s.OptText(8);
  r.tags = s.Text(9);
  r.created_at = s.Text(10);
  r.started_at = s.OptText(11);
  r.finished_at = s.OptText(12);
  r.attempt = static_cast<int>(s.Int(13));
  r.error = s.OptText(14);
  r.lease_owner = s.OptText(15);
  r.lease_expires_at = s.Real(16);
  r.cancel_requested = s.Int(17) != 0;
  r.timeout_s = s.Real(18);
  r.version = s.Int(19);
  r.sweep_id = s.OptText(20);
  r.sweep_index = s.IsNull(21) ? -1 : static_cast<int>(s.Int(21));
  r.reused_from = s.OptText(22);
  r.live = s.OptText(23);
  r.project = s.Text(24);
  r.created_by = s.Text(25);
  r.note = s.OptText(26);
  r.executor = s.Text(27);
  r.slurm_job_id = s.OptText(28);
  return r;
}

bool IsDiskFull(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const SqliteError& e) {
    return e.disk_full();
  } catch (...) {
    return false;
  }
}

std::optional<JobRecord> SelectJob(Connection& db, const std::string& id, const Scope& scope) {
  Sql sql(std::string("SELECT ") + kJobColumns + " FROM jobs");
  sql.Add(" WHERE id = ?", id);
  AddScope(sql, scope);
  auto s = db.Prepare(sql.text());
  sql.BindAll(s);
  if (!s.Step()) return std::nullopt;
  return ReadJob(s);
}

namespace {

void AuditIn(Connection& db, const AuditEntry& e) {
  auto s = db.Prepare(
      "INSERT INTO audit (at, actor, project, action, target, detail) VALUES (?1, ?2, ?3, ?4, "
      "?5, ?6)");
  s.Bind(1, e.at.empty() ? Rfc3339Now() : e.at)
      .Bind(2, e.actor)
      .Bind(3, e.project)
      .Bind(4, e.action)
      .Bind(5, e.target)
      .Bind(6, e.detail)
      .Run();
}

void ReplaceTags(Connection& db, std::int64_t seq, const std::vector<std::string>& tags) {
  db.Prepare("DELETE FROM job_tags WHERE job_seq = ?1").Bind(1, seq).Run();
  for (const auto& tag : tags) {
    auto t = db.Prepare("INSERT OR IGNORE INTO job_tags (tag, job_seq) VALUES (?1, ?2)");
    t.Bind(1, tag).Bind(2, seq).Run();
  }
}

}  // namespace

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string Rfc3339Now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

// ULID-like: 48-bit millisecond time + 80 random bits in Crockford base32, so ids sort by
// creation time and never collide across processes.
std::string NewJobId() { return NewId('j'); }

std::string NewId(char prefix) {
  static constexpr char kAlphabet[] = "0123456789abcdefghjkmnpqrstvwxyz";
  thread_local std::mt19937_64 rng{std::random_device{}() ^
                                   (static_cast<std::uint64_t>(UnixNow() * 1e6) << 1)};
  const auto ms =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  std::string id(1, prefix);
  for (int shift = 45; shift >= 0; shift -= 5) id.push_back(kAlphabet[(ms >> shift) & 31]);
  const std::uint64_t r1 = rng(), r2 = rng();
  for (int i = 0; i < 8; ++i) id.push_back(kAlphabet[(r1 >> (5 * i)) & 31]);
  for (int i = 0; i < 8; ++i) id.push_back(kAlphabet[(r2 >> (5 * i)) & 31]);
  return id;
}

namespace {

// Creates the database file 0600 before SQLite opens it: its -wal and -shm files copy the main
// file's mode, so job specs and results are readable by the service's user only.
void CreatePrivateFile(const std::string& path) {
  if (path.empty() || path == ":memory:") return;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd >= 0) ::close(fd);
}

}  // namespace

Store::Store(std::string path, StoreOptions options)
    : path_(std::move(path)), options_(options), artifacts_(ResultArtifacts::FolderFor(path_)) {
  CreatePrivateFile(path_);
  writer_db_ = std::make_unique<Connection>(path_, false);
  writer_db_->Exec("PRAGMA journal_mode=WAL");
  SetBatchDurability(true);
  writer_db_->Exec("PRAGMA foreign_keys=ON");
  writer_db_->Exec("PRAGMA wal_autocheckpoint=0");
  writer_db_->Exec("PRAGMA journal_size_limit=" + std::to_string(options_.wal_size_limit_bytes));
  // Called after each commit that wrote frames: the WAL's frame count (the checkpoint threshold)
  // and the sign of activity that postpones the idle TRUNCATE. (Commits that change nothing,
  // such as the reaper's every second, write no frames and do not count.)
  sqlite3_wal_hook(
      writer_db_->raw(),
      [](void* self, sqlite3*, const char*, int frames) {
        auto* store = static_cast<Store*>(self);
        store->wal_frames_ = frames;
        ++store->commits_;
        ++(store->writer_synchronous_full_.value_or(true) ? store->full_commits_
                                                          : store->normal_commits_);
        return SQLITE_OK;
      },
      this);
  Migrate(*writer_db_);
  checkpoint_db_ = std::make_unique<Connection>(path_, false);
  // A connection that has read nothing has not opened the WAL, and its checkpoint call returns OK
  // having copied nothing: read once so the checkpointer really checkpoints.
  checkpoint_db_->Exec("SELECT count(*) FROM sqlite_master");
  // TRUNCATE waits on the busy handler for readers and the writer; keep that wait short.
  sqlite3_busy_timeout(checkpoint_db_->raw(), 100);
  for (int i = 0; i < options_.read_connections; ++i) {
    auto reader = std::make_unique<Connection>(path_, true);
    reader->Exec("PRAGMA query_only=1");
    // In WAL mode every commit by the writer makes a reader drop its whole page cache at its next
    // read; mapped pages are read in place instead of copied back through pread each time.
    reader->Exec("PRAGMA mmap_size=" + std::to_string(options_.reader_mmap_bytes));
    idle_readers_.push_back(std::move(reader));
  }
  RemoveOrphanArtifacts();
  writer_ = std::thread([this] { WriterLoop(); });
  checkpointer_ = std::thread([this] { CheckpointLoop(); });
}

void Store::RemoveOrphanArtifacts() {
  if (!artifacts_.enabled()) return;
  std::set<std::string> referenced;
  auto s = writer_db_->Prepare("SELECT artifact FROM results WHERE artifact IS NOT NULL");
  while (s.Step()) referenced.insert(s.Text(0));
  // Written by a worker that crashed before its finish committed. Ten minutes: another process
  // sharing this database may be between writing a file and committing the row that names it.
  const int removed = artifacts_.RemoveUnreferenced(referenced, 600.0);
  if (removed > 0) {
    std::fprintf(stderr, "cablessail: removed %d result artifact(s) no job names\n", removed);
  }
}

void Store::CheckpointLoop() {
  std::uint64_t seen_commits = commits_;
  auto last_write = std::chrono::steady_clock::now();
  bool truncated = false;
  std::unique_lock lock(write_mutex_);
  while (!stopping_) {
    checkpoint_cv_.wait_for(lock, std::chrono::duration<double>(options_.checkpoint_interval_s));
    if (stopping_) break;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    if (commits_ != seen_commits) {
      seen_commits = commits_;
      last_write = now;
      truncated = false;
    }
    const bool idle =
        !truncated && now - last_write >= std::chrono::duration<double>(options_.idle_checkpoint_s);
    if (idle) {
      truncated = CheckpointTruncate();
    } else if (wal_frames_ >= options_.checkpoint_frames / 2) {
      CheckpointPassive();  // the bulk of the copying, off the writer's thread
    }
    lock.lock();
  }
}

void Store::CheckpointPassive() {
  int log_frames = 0, done_frames = 0;
  // PASSIVE never blocks the writer or readers; it copies what no reader still needs. Once all
  // frames are copied, the writer's next commit restarts the WAL from its beginning.
  if (sqlite3_wal_checkpoint_v2(checkpoint_db_->raw(), nullptr, SQLITE_CHECKPOINT_PASSIVE,
                                &log_frames, &done_frames) == SQLITE_OK &&
      done_frames > 0) {
    ++passive_checkpoints_;
  }
}

bool Store::CheckpointTruncate() {
  // Copies every frame and truncates the WAL to zero bytes; BUSY (a reader or the writer is
  // active) just means trying again on the next idle tick.
  const int rc = sqlite3_wal_checkpoint_v2(checkpoint_db_->raw(), nullptr,
                                           SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  if (rc != SQLITE_OK) return false;
  ++truncate_checkpoints_;
  wal_frames_ = 0;
  return true;
}

StoreStats Store::Stats() const {
  StoreStats stats;
  struct stat st {};
  if (::stat((path_ + "-wal").c_str(), &st) == 0) stats.wal_bytes = st.st_size;
  stats.passive_checkpoints = passive_checkpoints_;
  stats.truncate_checkpoints = truncate_checkpoints_;
  stats.full_commits = full_commits_;
  stats.normal_commits = normal_commits_;
  stats.disk_full = disk_full_;
  return stats;
}

namespace {

// The artifacts the copy's rows name, copied beside it (an older database has no column for them).
int CopyArtifacts(Connection& copy, const std::string& db_path, const std::string& to_path) {
  auto has_column =
      copy.Prepare("SELECT count(*) FROM pragma_table_info('results') WHERE name = 'artifact'");
  if (!has_column.Step() || has_column.Int(0) == 0) return 0;
  const ResultArtifacts from(ResultArtifacts::FolderFor(db_path));
  const ResultArtifacts to(ResultArtifacts::FolderFor(to_path));
  auto s = copy.Prepare(
      "SELECT artifact, artifact_bytes, artifact_sha256 FROM results WHERE artifact IS NOT NULL");
  int copied = 0;
  while (s.Step()) {
    const ArtifactRef ref{s.Text(0), s.Text(2), s.Int(1)};
    // Read and checked whole: a damaged file is not copied as if it were the result.
    const auto text = from.Read(ref);
    if (!text) {
      throw SqliteError("backup: result artifact " + from.PathOf(ref) +
                        " is missing or damaged (purged during the backup? run it again)");
    }
    to.WriteAs(ref, *text);
    ++copied;
  }
  return copied;
}

}  // namespace

int BackupDatabase(const std::string& db_path, const std::string& to_path) {
  Connection source(db_path, true);
  CreatePrivateFile(to_path);
  Connection target(to_path, false);
  sqlite3_backup* backup = sqlite3_backup_init(target.raw(), "main", source.raw(), "main");
  if (backup == nullptr) throw SqliteError("backup: " + std::string(sqlite3_errmsg(target.raw())));
  int rc = SQLITE_OK;
  // A few hundred pages per step, so a server writing meanwhile is held up only briefly; a write
  // during the copy makes SQLite restart it, which the loop absorbs.
  do {
    rc = sqlite3_backup_step(backup, 256);
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) sqlite3_sleep(20);
  } while (rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED);
  sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) {
    throw SqliteError("backup: " + std::string(sqlite3_errstr(rc)), rc & 0xff);
  }
  // The copy is a plain rollback-journal file until a server opens it (which turns WAL back on).
  target.Exec("PRAGMA journal_mode=DELETE");
  return CopyArtifacts(target, db_path, to_path);
}

Store::~Store() {
  {
    std::lock_guard lock(write_mutex_);
    stopping_ = true;
  }
  write_cv_.notify_all();
  checkpoint_cv_.notify_all();
  if (writer_.joinable()) writer_.join();
  if (checkpointer_.joinable()) checkpointer_.join();
  CheckpointTruncate();
}

int Store::LatestSchemaVersion() { return static_cast<int>(std::size(kMigrations)); }

void Store::Migrate(Connection& db) {
  auto s = db.Prepare("PRAGMA user_version");
  s.Step();
  int version = static_cast<int>(s.Int(0));
  s.Run();  // done with it: an active statement would lock the tables a migration drops
  const int latest = static_cast<int>(std::size(kMigrations));
  if (version > latest) {
    throw SqliteError("database schema version " + std::to_string(version) +
                      " is newer than this server knows (" + std::to_string(latest) + ")");
  }
  for (; version < latest; ++version) {
    db.Exec("BEGIN IMMEDIATE");
    try {
      db.Exec(kMigrations[version]);
      db.Exec("PRAGMA user_version=" + std::to_string(version + 1));
      db.Exec("COMMIT");
    } catch (...) {
      db.Exec("ROLLBACK");
      throw;
    }
  }
  schema_version_ = version;
}

void Store::SetBatchDurability(bool durable) {
  const bool full = durable && options_.synchronous != "normal";
  if (writer_synchronous_full_ == full) return;
  writer_db_->Exec(full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  writer_synchronous_full_ = full;
}

void Store::Write(WriteOp op, Durability durability) {
  WriteAsync(std::move(op), durability).get();  // rethrows the op's exception
}

std::future<void> Store::WriteAsync(WriteOp op, Durability durability) {
  std::future<void> done;
  {
    std::lock_guard lock(write_mutex_);
    if (stopping_) throw SqliteError("store is closing");
    pending_.push_back({std::move(op), durability, {}});
    done = pending_.back().done.get_future();
  }
  write_cv_.notify_one();
  return done;
}

void Store::WriterLoop() {
  Connection& db = *writer_db_;
  for (;;) {
    std::deque<PendingWrite> batch;
    {
      std::unique_lock lock(write_mutex_);
      write_cv_.wait(lock, [this] { return stopping_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopping and drained
      batch.swap(pending_);
    }
    // One durable write in the batch makes the whole commit durable (and, in WAL mode, every
    // earlier NORMAL commit with it).
    SetBatchDurability(std::any_of(batch.begin(), batch.end(), [](const PendingWrite& w) {
      return w.durability == Durability::kDurable;
    }));
    // One transaction for the batch; a savepoint per op so one failing op rolls back alone.
    std::vector<std::exception_ptr> failures(batch.size());
    bool out_of_space = false;
    try {
      db.Exec("BEGIN IMMEDIATE");
      for (size_t i = 0; i < batch.size(); ++i) {
        db.Exec("SAVEPOINT op");
        try {
          batch[i].op(db);
          db.Exec("RELEASE op");
        } catch (...) {
          failures[i] = std::current_exception();
          out_of_space = out_of_space || IsDiskFull(failures[i]);
          db.Exec("ROLLBACK TO op");
          db.Exec("RELEASE op");
        }
      }
      db.Exec("COMMIT");
    } catch (...) {
      auto error = std::current_exception();
      out_of_space = out_of_space || IsDiskFull(error);
      try {
        db.Exec("ROLLBACK");
      } catch (...) {
      }
      // SQLite may roll a full disk's transaction back itself, so the error seen here can be a
      // later "no such savepoint"; callers must still learn that the disk was full.
      if (out_of_space && !IsDiskFull(error)) {
        error = std::make_exception_ptr(SqliteError("database or disk is full", SQLITE_FULL));
      }
      for (auto& f : failures) f = error;
    }
    disk_full_ = out_of_space;
    // Under a steady stream of commits the background checkpoint never catches up with the last
    // frame, and the WAL restarts only once every frame is copied: it grew to 300 MB in 10,000
    // submissions. So past the threshold the writer copies the (few) frames the background has
    // not, between two batches, and its next transaction starts the WAL again from the top.
    if (wal_frames_ >= options_.checkpoint_frames) {
      int log_frames = 0, done_frames = 0;
      if (sqlite3_wal_checkpoint_v2(db.raw(), nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames,
                                    &done_frames) == SQLITE_OK &&
          done_frames == log_frames) {
        wal_frames_ = 0;
        ++passive_checkpoints_;
      }
    }
    for (size_t i = 0; i < batch.size(); ++i) {
      if (failures[i]) {
        batch[i].done.set_exception(failures[i]);
      } else {
        batch[i].done.set_value();
      }
    }
  }
}

namespace {
// Idempotency keys are per project and user: another team's key can never replay into their job.
std::string ScopedKey(const NewJob& job) {
  return job.project + "\n" + job.created_by + "\n" + *job.idempotency_key;
}
}  // namespace

InsertOutcome Store::Insert(const NewJob& job) {
  InsertOutcome outcome{InsertOutcome::Status::kCreated, {}};
  Write([&](Connection& db) {
    if (job.idempotency_key) {
      auto s = db.Prepare(std::string("SELECT ") + kJobColumns +
                          ", request_hash FROM jobs WHERE idempotency_key = ?1");
      s.Bind(1, ScopedKey(job));
      if (s.Step()) {
        outcome.job = ReadJob(s);
        outcome.status = s.Text(kJobColumnCount) == job.request_hash
                             ? InsertOutcome::Status::kExisting
                             : InsertOutcome::Status::kKeyConflict;
        return;
      }
    }
    nlohmann::json tags = job.tags;
    auto s = db.Prepare(
        "INSERT INTO jobs (id, kind, state, spec, spec_hash, engine_version, name, tags, "
        "created_at, timeout_s, idempotency_key, request_hash, project, created_by, executor) "
        "VALUES (?1, ?2, 'queued', ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
    const std::string id = NewJobId();
    s.Bind(1, id)
        .Bind(2, job.kind)
        .Bind(3, job.spec)
        .Bind(4, job.spec_hash)
        .Bind(5, job.engine_version)
        .Bind(6, job.name)
        .Bind(7, tags.dump())
        .Bind(8, Rfc3339Now())
        .Bind(9, job.timeout_s)
        .Bind(10, job.idempotency_key ? std::optional<std::string>(ScopedKey(job)) : std::nullopt)
        .Bind(11, job.request_hash)
        .Bind(12, job.project)
        .Bind(13, job.created_by)
        .Bind(14, job.executor);
    s.Run();
    const std::int64_t seq = sqlite3_last_insert_rowid(db.raw());
    ReplaceTags(db, seq, job.tags);
    AuditIn(db, {0, "", job.created_by, job.project, "submit", id, job.kind});
    outcome.job = *SelectJob(db, id, Scope::All());
  });
  return outcome;
}

std::optional<JobRecord> Store::Get(const std::string& id, const Scope& scope) {
  return Read([&](Connection& db) { return SelectJob(db, id, scope); });
}

std::optional<StoredResult> Store::GetStoredResult(const std::string& id, const Scope& scope) {
  return Read([&](Connection& db) -> std::optional<StoredResult> {
    // A reused sweep child links to the job that computed its result.
    Sql sql;
    sql.Add(
        std::string("SELECT ") + kStoredResultColumns +
            " FROM jobs j JOIN results r ON r.job_seq = COALESCE((SELECT o.seq FROM jobs o WHERE "
            "o.id = j.reused_from), j.seq) WHERE j.id = ?",
        id);
    AddScope(sql, scope, "j.project");
    auto s = db.Prepare(sql.text());
    sql.BindAll(s);
    if (!s.Step()) return std::nullopt;
    return StoredResultOf(s, 0);
  });
}

std::optional<std::string> Store::GetResult(const std::string& id, const Scope& scope) {
  auto stored = GetStoredResult(id, scope);
  if (!stored) return std::nullopt;
  return ResultText(std::move(*stored));
}

std::string Store::ResultText(StoredResult stored) const {
  if (!stored.artifact) return std::move(stored.text);
  auto text = artifacts_.Read(*stored.artifact);
  if (!text) {
    throw SqliteError("result artifact " + artifacts_.PathOf(*stored.artifact) +
                          " is missing or does not match its stored size and SHA-256",
                      SQLITE_CORRUPT);
  }
  return std::move(*text);
}

std::map<std::string, std::int64_t> Store::CountByState() {
  return Read([&](Connection& db) {
    std::map<std::string, std::int64_t> counts;  // every state, those with no job at 0
    for (JobState state : kJobStates) counts[std::string(StateName(state))] = 0;
    auto s = db.Prepare("SELECT state, COUNT(*) FROM jobs GROUP BY state");
    while (s.Step()) counts[s.Text(0)] = s.Int(1);
    return counts;
  });
}

namespace {

// Sweeps with queued children that already run max_parallel of them: their children wait.
constexpr const char* kSaturatedSweeps =
    "SELECT s.id FROM sweeps s WHERE s.max_parallel IS NOT NULL AND EXISTS (SELECT 1 FROM jobs q "
    "WHERE q.sweep_id = s.id AND q.state = 'queued') AND s.max_parallel <= (SELECT COUNT(*) FROM "
    "jobs c WHERE c.sweep_id = s.id AND c.state = 'running')";

std::optional<JobRecord> ClaimIn(Connection& db, const std::string& owner, double lease_s,
                                 int min_claimable) {
  std::optional<JobRecord> claimed;
  const std::string claimable =
      "state = 'queued' AND executor = 'local' AND (sweep_id IS NULL OR sweep_id NOT IN (" +
      std::string(kSaturatedSweeps) + "))";
  // A claim ahead takes a job only while at least `min_claimable` wait, so it never holds one
  // back from an idle worker (the count stops at that many: no scan of a long queue).
  const std::string enough = min_claimable > 1
                                 ? " AND (SELECT count(*) FROM (SELECT 1 FROM jobs WHERE " +
                                       claimable + " LIMIT ?4)) >= ?4"
                                 : "";
  auto s = db.Prepare(
      "UPDATE jobs SET state = 'running', attempt = attempt + 1, "
      "started_at = ?1, lease_owner = ?2, lease_expires_at = ?3, "
      "version = version + 1 WHERE seq = (SELECT seq FROM jobs WHERE " +
      claimable + " ORDER BY seq LIMIT 1)" + enough + " RETURNING " + kJobColumns);
  s.Bind(1, Rfc3339Now()).Bind(2, owner).Bind(3, UnixNow() + lease_s);
  if (min_claimable > 1) s.Bind(4, min_claimable);
  if (s.Step()) claimed = ReadJob(s);
  s.Run();
  return claimed;
}

}  // namespace

std::optional<JobRecord> Store::ClaimNext(const std::string& owner, double lease_s) {
  std::optional<JobRecord> claimed;
  Write([&](Connection& db) { claimed = ClaimIn(db, owner, lease_s, 1); },
        Durability::kRecoverable);
  return claimed;
}

std::vector<std::string> Store::Heartbeat(const std::string& owner,
                                          const std::map<std::string, double>& progress,
                                          double lease_s,
                                          const std::map<std::string, std::string>& live) {
  std::vector<std::string> cancel;
  if (progress.empty()) return cancel;
  Write(
      [&](Connection& db) {
        for (const auto& [id, fraction] : progress) {
          auto s = db.Prepare(
              "UPDATE jobs SET lease_expires_at = ?1, progress = ?2, live = COALESCE(?5, live), "
              "version = version + (progress <> ?2 OR (?5 IS NOT NULL AND live IS NOT ?5)) "
              "WHERE id = ?3 AND lease_owner = ?4 AND state = 'running' RETURNING "
              "cancel_requested");
          s.Bind(1, UnixNow() + lease_s).Bind(2, fraction).Bind(3, id).Bind(4, owner);
          const auto it = live.find(id);
          s.Bind(5, it == live.end() ? std::optional<std::string>() : it->second);
          if (s.Step() && s.Int(0) != 0) cancel.push_back(id);
          s.Run();
        }
      },
      Durability::kRecoverable);
  return cancel;
}

namespace {

// Moves a running job held by `owner` to a final state; false if the lease was lost.
bool Finish(Connection& db, const std::string& id, const std::string& owner, JobState state,
            const std::optional<std::string>& error) {
  auto s = db.Prepare(
      "UPDATE jobs SET state = ?1, finished_at = ?2, error = ?3, lease_owner = NULL, "
      "progress = CASE WHEN ?1 = 'succeeded' THEN 1 ELSE progress END, version = version + 1 "
      "WHERE id = ?4 AND lease_owner = ?5 AND state = 'running'");
  s.Bind(1, std::string(StateName(state)))
      .Bind(2, Rfc3339Now())
      .Bind(3, error)
      .Bind(4, id)
      .Bind(5, owner);
  s.Run();
  return db.Changes() == 1;
}

}  // namespace

namespace {

bool RequeueIn(Connection& db, const std::string& id, const std::string& owner) {
  auto s = db.Prepare(
      "UPDATE jobs SET state = 'queued', attempt = attempt - 1, lease_owner = NULL, "
      "started_at = NULL, progress = 0, live = NULL, version = version + 1 "
      "WHERE id = ?1 AND lease_owner = ?2 AND state = 'running'");
  s.Bind(1, id).Bind(2, owner).Run();
  return db.Changes() == 1;
}

void CollectNumbers(const nlohmann::json& v, const std::string& pointer,
                    Store::ResultNumbers& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (IsIndexableKey(it.key())) CollectNumbers(it.value(), pointer + "/" + it.key(), out);
    }
  } else if (v.is_number()) {
    out.emplace_back(pointer, v.get<double>());
  } else if (v.is_boolean()) {
    out.emplace_back(pointer, v.get<bool>() ? 1.0 : 0.0);
  }
}

// `job_seq`: the results row's rowid (its INTEGER PRIMARY KEY), so no lookup per number.
void IndexResultNumbers(Connection& db, std::int64_t job_seq, const Store::ResultNumbers& numbers) {
  for (const auto& [pointer, value] : numbers) {
    db.Prepare("INSERT OR IGNORE INTO result_numbers (pointer, value, job_seq) VALUES (?1, ?2, ?3)")
        .Bind(1, pointer)
        .Bind(2, value)
        .Bind(3, job_seq)
        .Run();
  }
}

}  // namespace

bool FinishIn(Connection& db, const Store::Finish& f, const std::string& owner) {
  if (f.state == JobState::kQueued) return RequeueIn(db, f.id, owner);
  if (!Finish(db, f.id, owner, f.state, f.error)) return false;
  if (f.artifact) {
    auto s = db.Prepare(
        "INSERT INTO results (job_seq, result, artifact, artifact_bytes, artifact_sha256) "
        "SELECT seq, '{}', ?1, ?2, ?3 FROM jobs WHERE id = ?4");
    s.Bind(1, f.artifact->file).Bind(2, f.artifact->bytes).Bind(3, f.artifact->sha256);
    s.Bind(4, f.id).Run();
    IndexResultNumbers(db, sqlite3_last_insert_rowid(db.raw()), f.numbers.value());
  } else if (f.result) {
    auto s =
        db.Prepare("INSERT INTO results (job_seq, result) SELECT seq, ?1 FROM jobs WHERE id = ?2");
    s.Bind(1, *f.result).Bind(2, f.id).Run();
    IndexResultNumbers(db, sqlite3_last_insert_rowid(db.raw()),
                       f.numbers ? *f.numbers : Store::NumbersOf(nlohmann::json::parse(*f.result)));
  }
  if (f.collected) {
    auto s = db.Prepare("UPDATE jobs SET collected = ?1 WHERE id = ?2");
    s.Bind(1, *f.collected).Bind(2, f.id).Run();
  }
  return true;
}

Store::FinishOutcome Store::FinishAndClaim(Finish* finish, const std::string& owner, double lease_s,
                                           bool claim) {
  return FinishAndClaimAsync(finish, owner, lease_s, claim ? 1 : 0).Get();
}

Store::PendingFinish Store::FinishAndClaimAsync(Finish* finish, const std::string& owner,
                                                double lease_s, int min_claimable,
                                                std::function<void(const JobRecord&)> on_claim) {
  if (finish) StageResult(*finish);
  PendingFinish pending;
  pending.store_ = this;
  pending.finish_ = finish;
  pending.out_ = std::make_shared<FinishOutcome>();
  pending.done_ = WriteAsync(
      [finish, owner, lease_s, min_claimable, on_claim = std::move(on_claim),
       out = pending.out_](Connection& db) {
        if (finish) out->finished = FinishIn(db, *finish, owner);
        if (min_claimable > 0) out->next = ClaimIn(db, owner, lease_s, min_claimable);
        if (out->next && on_claim) on_claim(*out->next);
      },
      Durability::kRecoverable);
  return pending;
}

Store::FinishOutcome Store::PendingFinish::Get() {
  done_.get();  // rethrows the write's error (the staged artifact stays for the retry)
  if (finish_ && !out_->finished) store_->DiscardStaged(*finish_);
  return std::move(*out_);
}

void Store::StageResult(Finish& f) {
  if (f.artifact) return artifacts_.Touch(f.artifact->file);  // a retry: written already
  if (!f.result || f.result->size() <= options_.result_inline_bytes || !artifacts_.enabled()) {
    return;
  }
  if (!f.numbers) f.numbers = NumbersOf(nlohmann::json::parse(*f.result));
  try {
    f.artifact = artifacts_.Write(f.id, *f.result);
  } catch (const SqliteError& e) {
    if (e.disk_full()) disk_full_ = true;  // /healthz says so until a write succeeds again
    throw;
  }
  f.result.reset();
}

void Store::DiscardStaged(const Finish& f) {
  if (f.artifact) artifacts_.Remove(f.artifact->file);
}

Store::ResultNumbers Store::NumbersOf(const nlohmann::json& result) {
  ResultNumbers numbers;
  CollectNumbers(result, "", numbers);
  return numbers;
}

namespace {

Store::Finish Ending(const std::string& id, JobState state) {
  Store::Finish f;
  f.id = id;
  f.state = state;
  return f;
}

}  // namespace

bool Store::Complete(const std::string& id, const std::string& owner, const std::string& result) {
  Finish f = Ending(id, JobState::kSucceeded);
  f.result = result;
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::Fail(const std::string& id, const std::string& owner, const std::string& problem) {
  Finish f = Ending(id, JobState::kFailed);
  f.error = problem;
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::FinishCancelled(const std::string& id, const std::string& owner) {
  Finish f = Ending(id, JobState::kCancelled);
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::Requeue(const std::string& id, const std::string& owner) {
  Finish f = Ending(id, JobState::kQueued);
  return FinishAndClaim(&f, owner, 0, false).finished;
}

CancelOutcome Store::RequestCancel(const std::string& id, const Scope& scope,
                                   const std::optional<std::string>& owner,
                                   const std::string& actor) {
  CancelOutcome outcome = CancelOutcome::kNotFound;
  Write([&](Connection& db) {
    auto job = SelectJob(db, id, scope);
    if (!job) return;
    if (owner && job->created_by != *owner) {
      outcome = CancelOutcome::kForbidden;
      return;
    }
    if (job->state == JobState::kQueued) {
      auto s = db.Prepare(
          "UPDATE jobs SET state = 'cancelled', finished_at = ?1, version = version + 1 "
          "WHERE id = ?2");
      s.Bind(1, Rfc3339Now()).Bind(2, id).Run();
      outcome = CancelOutcome::kCancelled;
    } else if (job->state == JobState::kRunning) {
      auto s =
          db.Prepare("UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE id = ?1");
      s.Bind(1, id).Run();
      outcome = CancelOutcome::kRequested;
    } else {
      outcome = CancelOutcome::kFinished;
      return;
    }
    AuditIn(db, {0, "", actor, job->project, "cancel", id, ""});
  });
  return outcome;
}

std::pair<int, int> Store::RecoverExpired(int max_attempts) {
  std::pair<int, int> counts{0, 0};
  Write([&](Connection& db) {
    const double now = UnixNow();
    nlohmann::json problem = {{"type", "urn:cablessail:problem:worker-lost"},
                              {"title", "Job failed"},
                              {"status", 500},
                              {"detail", "the worker running this job was lost " +
                                             std::to_string(max_attempts) + " time(s); giving up"},
                              {"errors", nlohmann::json::array()},
                              {"reason", "worker_lost"}};
    auto fail = db.Prepare(
        "UPDATE jobs SET state = 'failed', finished_at = ?1, error = ?2, lease_owner = NULL, "
        "version = version + 1 WHERE state = 'running' AND lease_expires_at < ?3 AND attempt >= "
        "?4");
    fail.Bind(1, Rfc3339Now()).Bind(2, problem.dump()).Bind(3, now).Bind(4, max_attempts).Run();
    counts.second = static_cast<int>(db.Changes());
    auto requeue = db.Prepare(
        "UPDATE jobs SET state = 'queued', lease_owner = NULL, started_at = NULL, progress = 0, "
        "live = NULL, "
        "version = version + 1 WHERE state = 'running' AND lease_expires_at < ?1");
    requeue.Bind(1, now).Run();
    counts.first = static_cast<int>(db.Changes());
  });
  return counts;
}

namespace {

// The operator, checked: it is spliced into SQL (values are always bound).
const std::string& Op(const FieldFilter& f) {
  static const auto& kOps = *new const std::set<std::string>{"=", "!=", "<", "<=", ">", ">="};
  if (!kOps.count(f.op)) throw SqliteError("unknown operator " + f.op);
  return f.op;
}

bool UsesNumberIndex(const FieldFilter& f) {
  return f.on_result && !f.index_pointer.empty() && std::holds_alternative<double>(f.value);
}

// A numeric result filter that matches at most this many jobs collects them into a set, which
// the newest-first scan then probes; one that matches more is checked job by job during that
// scan (an index seek each), which finds a page of matches after a few rows instead of first
// building a set of most of the store.
constexpr int kSetFilterMaxMatches = 2000;

bool MatchesBroadly(Connection& db, const FieldFilter& f) {
  auto s = db.Prepare(
      "SELECT count(*) FROM (SELECT 1 FROM result_numbers WHERE pointer = ?1 AND value " + Op(f) +
      " ?2 LIMIT ?3)");
  s.Bind(1, f.index_pointer).Bind(2, std::get<double>(f.value));
  s.Bind(3, static_cast<std::int64_t>(kSetFilterMaxMatches));
  const bool broad = s.Step() && s.Int(0) >= kSetFilterMaxMatches;
  s.Run();
  return broad;
}

void AddFieldFilter(Sql& sql, const FieldFilter& f, bool broad) {
  const std::string& op = Op(f);
  if (UsesNumberIndex(f)) {
    sql.Add(broad ? " AND EXISTS (SELECT 1 FROM result_numbers n WHERE n.job_seq = jobs.seq AND "
                    "n.pointer = ?"
                  : " AND seq IN (SELECT job_seq FROM result_numbers WHERE pointer = ?",
            f.index_pointer);
    sql.Add(std::string(broad ? " AND n.value " : " AND value ") + op + " ?)",
            std::get<double>(f.value));
    return;
  }
  sql.Add(f.on_result ? " AND json_extract(r.result, ?)" : " AND json_extract(spec, ?)", f.path);
  if (std::holds_alternative<std::monostate>(f.value)) {
    sql.Add(op == "!=" ? " IS NOT NULL" : " IS NULL");
  } else if (const auto* d = std::get_if<double>(&f.value)) {
    sql.Add(" " + op + " ?", *d);
  } else {
    sql.Add(" " + op + " ?", std::get<std::string>(f.value));
  }
}

bool NeedsResultJoin(const ListFilter& f, bool ordering_by_json) {
  return ordering_by_json || std::any_of(f.where.begin(), f.where.end(), [](const FieldFilter& w) {
           return w.on_result && !UsesNumberIndex(w);
         });
}

// The WHERE terms every listing shares: scope, columns, tags, name, times and field filters.
// `broad[i]`: where[i] is an indexed numeric filter that matches broadly (MatchesBroadly).
void AddJobFilters(Sql& sql, const ListFilter& f, const std::vector<bool>& broad) {
  AddScope(sql, f.scope);
  const auto eq = [&](const char* column, const std::optional<std::string>& v) {
    if (v) sql.Add(std::string(" AND ") + column + " = ?", *v);
  };
  if (f.state) eq("state", std::string(StateName(*f.state)));
  eq("kind", f.kind);
  eq("created_by", f.created_by);
  eq("project", f.project);
  eq("spec_hash", f.spec_hash);
  eq("sweep_id", f.sweep);
  for (const auto& tag : f.tags) {
    sql.Add(" AND seq IN (SELECT job_seq FROM job_tags WHERE tag = ?)", tag);
  }
  if (f.name_contains) sql.Add(" AND instr(lower(name), lower(?)) > 0", *f.name_contains);
  if (f.created_from) sql.Add(" AND created_at >= ?", *f.created_from);
  if (f.created_to) sql.Add(" AND created_at <= ?", *f.created_to);
  if (f.finished_from) sql.Add(" AND finished_at >= ?", *f.finished_from);
  if (f.finished_to) sql.Add(" AND finished_at <= ?", *f.finished_to);
  for (size_t i = 0; i < f.where.size(); ++i) AddFieldFilter(sql, f.where[i], broad[i]);
}

void AddPage(Sql& sql, std::int64_t limit, std::int64_t offset) {
  sql.Add(" LIMIT ?", limit);
  sql.Add(" OFFSET ?", offset);
}

Sql SearchSql(const ListFilter& f, const std::vector<bool>& broad) {
  Sql sql(std::string("SELECT ") + kJobColumns + " FROM jobs");
  if (NeedsResultJoin(f, f.order_result_path.has_value())) {
    sql.Add(" LEFT JOIN results r ON r.job_seq = jobs.seq");
  }
  sql.Add(" WHERE 1=1");
  AddJobFilters(sql, f, broad);
  const std::string dir = f.descending ? " DESC" : " ASC";
  if (f.order_result_path) {
    sql.Add(" ORDER BY (json_extract(r.result, ?) IS NULL)", *f.order_result_path);
    sql.Add(", json_extract(r.result, ?)" + dir, *f.order_result_path);
    sql.Add(", seq" + dir);
  } else if (!f.order_column.empty()) {
    static const auto& kColumns =
        *new const std::set<std::string>{"created_at", "started_at", "finished_at"};
    if (!kColumns.count(f.order_column)) throw SqliteError("cannot order by " + f.order_column);
    sql.Add(" ORDER BY (" + f.order_column + " IS NULL), " + f.order_column + dir + ", seq" + dir);
  } else {
    if (f.before_seq) sql.Add(" AND seq < ?", *f.before_seq);
    sql.Add(" ORDER BY seq DESC");
  }
  AddPage(sql, f.limit, f.offset);
  return sql;
}

// order_by an indexed result number, first part: the jobs that have a number there, walked in
// value order along the index (pointer, value, job_seq) itself, so a page costs its own rows and
// not a sort of the store. `count`: how many such jobs match instead.
Sql NumberOrderSql(const ListFilter& f, const std::vector<bool>& broad, bool count,
                   std::int64_t limit, std::int64_t offset) {
  Sql sql(std::string("SELECT ") + (count ? "count(*)" : kJobColumns) +
          " FROM result_numbers o CROSS JOIN jobs ON jobs.seq = o.job_seq");
  if (NeedsResultJoin(f, false)) sql.Add(" LEFT JOIN results r ON r.job_seq = jobs.seq");
  sql.Add(" WHERE o.pointer = ?", f.order_index_pointer);
  AddJobFilters(sql, f, broad);
  if (count) return sql;
  const std::string dir = f.descending ? " DESC" : " ASC";
  sql.Add(" ORDER BY o.value" + dir + ", o.job_seq" + dir);
  AddPage(sql, limit, offset);
  return sql;
}

// Second part: the jobs without a number there (another value, or none), ordered as before.
Sql NonNumberOrderSql(const ListFilter& f, const std::vector<bool>& broad, std::int64_t limit,
                      std::int64_t offset) {
  Sql sql(std::string("SELECT ") + kJobColumns +
          " FROM jobs LEFT JOIN results r ON r.job_seq = jobs.seq");
  sql.Add(
      " WHERE NOT EXISTS (SELECT 1 FROM result_numbers o WHERE o.job_seq = jobs.seq AND "
      "o.pointer = ?)",
      f.order_index_pointer);
  AddJobFilters(sql, f, broad);
  const std::string dir = f.descending ? " DESC" : " ASC";
  sql.Add(" ORDER BY (json_extract(r.result, ?) IS NULL)", *f.order_result_path);
  sql.Add(", json_extract(r.result, ?)" + dir, *f.order_result_path);
  sql.Add(", seq" + dir);
  AddPage(sql, limit, offset);
  return sql;
}

void AppendJobs(Connection& db, const Sql& sql, std::vector<JobRecord>& out) {
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  while (s.Step()) out.push_back(ReadJob(s));
}

}  // namespace

// Ordered by an indexed result number, numbers come first in the chosen direction, then the jobs
// whose value there is not a number, then those without one (so -/result/x lists the largest x
// first rather than strings).
std::vector<JobRecord> Store::List(const ListFilter& f) {
  return Read([&](Connection& db) {
    std::vector<bool> broad(f.where.size(), false);
    for (size_t i = 0; i < f.where.size(); ++i) {
      broad[i] = UsesNumberIndex(f.where[i]) && MatchesBroadly(db, f.where[i]);
    }
    std::vector<JobRecord> out;
    if (f.order_index_pointer.empty() || !f.order_result_path) {
      AppendJobs(db, SearchSql(f, broad), out);
      return out;
    }
    const std::int64_t limit = f.limit;
    AppendJobs(db, NumberOrderSql(f, broad, false, limit, f.offset), out);
    if (static_cast<std::int64_t>(out.size()) == limit) return out;
    // The numbered jobs ran out on this page: the rest of it comes from the others.
    std::int64_t numbered = f.offset + static_cast<std::int64_t>(out.size());
    if (out.empty() && f.offset > 0) {
      const Sql count = NumberOrderSql(f, broad, true, 0, 0);
      auto s = db.PrepareOnce(count.text());
      count.BindAll(s);
      numbered = s.Step() ? s.Int(0) : 0;
      s.Run();
    }
    const std::int64_t rest = limit - static_cast<std::int64_t>(out.size());
    AppendJobs(
        db, NonNumberOrderSql(f, broad, rest, std::max<std::int64_t>(0, f.offset - numbered)), out);
    return out;
  });
}

PatchOutcome Store::Update(const std::string& id, const Scope& scope, const JobPatch& patch,
                           std::optional<std::int64_t> if_version,
                           const std::optional<std::string>& owner, const std::string& actor) {
  PatchOutcome out{PatchOutcome::Status::kNotFound, std::nullopt};
  Write([&](Connection& db) {
    auto job = SelectJob(db, id, scope);
    if (!job) return;
    out.job = job;
    if (owner && job->created_by != *owner) {
      out.status = PatchOutcome::Status::kForbidden;
      return;
    }
    if (if_version && *if_version != job->version) {
      out.status = PatchOutcome::Status::kPreconditionFailed;
      return;
    }
    nlohmann::json changed = nlohmann::json::array();
    if (patch.name) {
      db.Prepare("UPDATE jobs SET name = ?1 WHERE seq = ?2")
          .Bind(1, *patch.name)
          .Bind(2, job->seq)
          .Run();
      changed.push_back("name");
    }
    if (patch.note) {
      db.Prepare("UPDATE jobs SET note = ?1 WHERE seq = ?2")
          .Bind(1, *patch.note)
          .Bind(2, job->seq)
          .Run();
      changed.push_back("note");
    }
    if (patch.tags) {
      db.Prepare("UPDATE jobs SET tags = ?1 WHERE seq = ?2")
          .Bind(1, nlohmann::json(*patch.tags).dump())
          .Bind(2, job->seq)
          .Run();
      ReplaceTags(db, job->seq, *patch.tags);
      changed.push_back("tags");
    }
    db.Prepare("UPDATE jobs SET version = version + 1 WHERE seq = ?1").Bind(1, job->seq).Run();
    AuditIn(db, {0, "", actor, job->project, "edit", id, changed.dump()});
    out.job = SelectJob(db, id, scope);
    out.status = PatchOutcome::Status::kUpdated;
  });
  return out;
}

std::vector<std::string> Store::Purge(const PurgeOptions& o) {
  std::vector<std::string> ids, artifact_files;
  Write([&](Connection& db) {
    Sql sql("SELECT seq, id, project FROM jobs WHERE state IN ('succeeded','failed','cancelled')");
    sql.Add(" AND finished_at < ?", o.finished_before);
    if (o.keep_tagged) sql.Add(" AND tags = '[]' AND note IS NULL");
    AddScope(sql, o.scope);
    auto s = db.PrepareOnce(sql.text());
    sql.BindAll(s);
    std::vector<std::tuple<std::int64_t, std::string, std::string>> rows;
    while (s.Step()) rows.emplace_back(s.Int(0), s.Text(1), s.Text(2));
    std::map<std::string, int> per_project;
    for (const auto& [seq, id, project] : rows) {
      ids.push_back(id);
      ++per_project[project];
      if (o.dry_run) continue;
      db.Prepare("DELETE FROM result_numbers WHERE job_seq = ?1").Bind(1, seq).Run();
      auto artifact = db.Prepare(
          "SELECT artifact FROM results WHERE job_seq = ?1 AND artifact "
          "IS NOT NULL");
      if (artifact.Bind(1, seq).Step()) artifact_files.push_back(artifact.Text(0));
      db.Prepare("DELETE FROM results WHERE job_seq = ?1").Bind(1, seq).Run();
      db.Prepare("DELETE FROM job_tags WHERE job_seq = ?1").Bind(1, seq).Run();
      db.Prepare("DELETE FROM jobs WHERE seq = ?1").Bind(1, seq).Run();
    }
    if (o.dry_run) return;
    for (const auto& [project, n] : per_project) {
      AuditIn(db,
              {0, "", o.actor, project, "purge", std::to_string(n) + " job(s)",
               "finished before " + o.finished_before + (o.keep_tagged ? ", kept tagged" : "")});
    }
  });
  // After the commit: a crash before this leaves files no row names, removed at the next start.
  for (const auto& file : artifact_files) artifacts_.Remove(file);
  return ids;
}

void Store::CreateToken(const TokenRecord& t, const std::string& actor) {
  Write([&](Connection& db) {
    auto s = db.Prepare(
        "INSERT INTO tokens (id, hash, user, project, role, created_at) VALUES (?1, ?2, ?3, ?4, "
        "?5, ?6)");
    s.Bind(1, t.id).Bind(2, t.hash).Bind(3, t.user).Bind(4, t.project).Bind(5, t.role);
    s.Bind(6, t.created_at).Run();
    AuditIn(db, {0, "", actor, t.project, "token_create", t.id, t.user + " as " + t.role});
  });
}

namespace {
constexpr const char* kTokenColumns = "id, hash, user, project, role, created_at, revoked_at";
TokenRecord ReadToken(const Statement& s) {
  return {s.Text(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5), s.OptText(6)};
}
}  // namespace

std::vector<TokenRecord> Store::ListTokens(const Scope& scope) {
  return Read([&](Connection& db) {
    Sql sql(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE 1=1");
    AddScope(sql, scope);
    sql.Add(" ORDER BY created_at, id");
    auto s = db.PrepareOnce(sql.text());
    sql.BindAll(s);
    std::vector<TokenRecord> out;
    while (s.Step()) out.push_back(ReadToken(s));
    return out;
  });
}

bool Store::RevokeToken(const std::string& id, const Scope& scope, const std::string& actor) {
  bool revoked = false;
  Write([&](Connection& db) {
    Sql sql;
    sql.Add("UPDATE tokens SET revoked_at = ?", Rfc3339Now());
    sql.Add(" WHERE id = ? AND revoked_at IS NULL", id);
    AddScope(sql, scope);
    sql.Add(" RETURNING project");
    auto s = db.PrepareOnce(sql.text());
    sql.BindAll(s);
    if (!s.Step()) return;
    const std::string project = s.Text(0);
    s.Run();
    revoked = true;
    AuditIn(db, {0, "", actor, project, "token_revoke", id, ""});
  });
  return revoked;
}

std::optional<TokenRecord> Store::FindToken(const std::string& hash) {
  return Read([&](Connection& db) -> std::optional<TokenRecord> {
    auto s = db.Prepare(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE hash = ?1");
    s.Bind(1, hash);
    if (!s.Step()) return std::nullopt;
    return ReadToken(s);
  });
}

void Store::Audit(const AuditEntry& entry) {
  Write([&](Connection& db) { AuditIn(db, entry); });
}

std::vector<AuditEntry> Store::ListAudit(const Scope& scope, int limit,
                                         std::optional<std::int64_t> before_seq) {
  return Read([&](Connection& db) {
    Sql sql("SELECT seq, at, actor, project, action, target, detail FROM audit WHERE 1=1");
    AddScope(sql, scope);
    if (before_seq) sql.Add(" AND seq < ?", *before_seq);
    sql.Add(" ORDER BY seq DESC LIMIT ?", static_cast<std::int64_t>(limit));
    auto s = db.PrepareOnce(sql.text());
    sql.BindAll(s);
    std::vector<AuditEntry> out;
    while (s.Step()) {
      out.push_back({s.Int(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5), s.Text(6)});
    }
    return out;
  });
}

}  // namespace cablessail::jobs
