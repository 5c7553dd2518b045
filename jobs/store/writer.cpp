// The writer thread and its group commit (README "Design": group commit).
#include "jobs/store/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <exception>
#include <vector>

namespace cablessail::jobs {
namespace {

bool IsDiskFull(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const SqliteError& e) {
    return e.disk_full();
  } catch (...) {
    return false;
  }
}

// The writer's page cache. A batch of finishes and claims (group commit) dirties a few MB; with
// SQLite's default of 2 MB it spilled pages to the WAL mid-transaction and re-read the rows it
// needed next (docs/benchmarks.md, group commit).
constexpr std::int64_t kWriterCacheBytes = 32ll << 20;

}  // namespace

void CreatePrivateFile(const std::string& path) {
  if (path.empty() || path == ":memory:") return;
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd >= 0) ::close(fd);
}

Writer::Writer(const std::string& path, const StoreOptions& options) : options_(options) {
  CreatePrivateFile(path);
  db_ = std::make_unique<Connection>(path, false);
  db_->Exec("PRAGMA journal_mode=WAL");
  SetBatchDurability(true);
  db_->Exec("PRAGMA foreign_keys=ON");
  db_->Exec("PRAGMA wal_autocheckpoint=0");
  db_->Exec("PRAGMA cache_size=-" + std::to_string(kWriterCacheBytes / 1024));
  db_->Exec("PRAGMA journal_size_limit=" + std::to_string(options_.wal_size_limit_bytes));
  // Called after each commit that wrote frames: the WAL's frame count (the checkpoint threshold)
  // and the sign of activity that postpones the idle TRUNCATE. (Commits that change nothing,
  // such as the reaper's every second, write no frames and do not count.)
  sqlite3_wal_hook(
      db_->raw(),
      [](void* self, sqlite3*, const char*, int frames) {
        auto* writer = static_cast<Writer*>(self);
        WalCounters& c = writer->counters_;
        c.frames = frames;
        ++c.commits;
        ++(writer->synchronous_full_.value_or(true) ? c.full_commits : c.normal_commits);
        if (writer->wal_listener_) writer->wal_listener_(frames);
        return SQLITE_OK;
      },
      this);
}

Writer::~Writer() { Stop(); }

void Writer::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void Writer::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::future<void> Writer::Submit(Op op, Durability durability) {
  std::future<void> done;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) throw SqliteError("store is closing");
    pending_.push_back({std::move(op), durability, {}});
    done = pending_.back().done.get_future();
  }
  cv_.notify_one();
  return done;
}

void Writer::SetBatchDurability(bool durable) {
  const bool full = durable && options_.synchronous != "normal";
  if (synchronous_full_ == full) return;
  db_->Exec(full ? "PRAGMA synchronous=FULL" : "PRAGMA synchronous=NORMAL");
  synchronous_full_ = full;
}

void Writer::Loop() {
  for (;;) {
    std::deque<Pending> batch;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [this] { return stopping_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopping and drained
      batch.swap(pending_);
    }
    // One durable write in the batch makes the whole commit durable (and, in WAL mode, every
    // earlier NORMAL commit with it).
    const bool durable = std::any_of(batch.begin(), batch.end(), [](const Pending& w) {
      return w.durability == Durability::kDurable;
    });
    SetBatchDurability(durable);
    std::vector<std::exception_ptr> failures(batch.size());
    const std::uint64_t commits_before = counters_.commits;
    if (Commit(batch, failures)) {
      counters_.disk_full = true;
    } else if (durable && counters_.commits != commits_before) {
      counters_.disk_full = false;  // new frames of a durable write found their space
    }
    CheckpointIfFull();
    for (size_t i = 0; i < batch.size(); ++i) {
      if (failures[i]) {
        batch[i].done.set_exception(failures[i]);
      } else {
        batch[i].done.set_value();
      }
    }
  }
}

bool Writer::Commit(std::deque<Pending>& batch, std::vector<std::exception_ptr>& failures) {
  Connection& db = *db_;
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
  return out_of_space;
}

void Writer::CheckpointIfFull() {
  // Under a steady stream of commits the background checkpoint never catches up with the last
  // frame, and the WAL restarts only once every frame is copied: it grew to 300 MB in 10,000
  // submissions. So past the threshold the writer copies the (few) frames the background has
  // not, between two batches, and its next transaction starts the WAL again from the top.
  if (counters_.frames < options_.checkpoint_frames) return;
  int log_frames = 0, done_frames = 0;
  if (sqlite3_wal_checkpoint_v2(db_->raw(), nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames,
                                &done_frames) == SQLITE_OK &&
      done_frames == log_frames) {
    counters_.frames = 0;
    ++counters_.passive_checkpoints;
  }
}

}  // namespace cablessail::jobs
