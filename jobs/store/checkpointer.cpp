// PASSIVE checkpoints from half the frame threshold on, a TRUNCATE once writes have paused.
#include "jobs/store/checkpointer.hpp"

#include <chrono>
#include <cstdint>

namespace cablessail::jobs {

Checkpointer::Checkpointer(const std::string& path, const StoreOptions& options,
                           WalCounters& counters)
    : options_(options), counters_(counters) {
  db_ = std::make_unique<Connection>(path, false);
  // A connection that has read nothing has not opened the WAL, and its checkpoint call returns OK
  // having copied nothing: read once so the checkpointer really checkpoints.
  db_->Exec("SELECT count(*) FROM sqlite_master");
  // TRUNCATE waits on the busy handler for readers and the writer; keep that wait short.
  sqlite3_busy_timeout(db_->raw(), 100);
}

Checkpointer::~Checkpointer() { Stop(); }

void Checkpointer::Start() {
  thread_ = std::thread([this] { Loop(); });
}

void Checkpointer::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Checkpointer::Loop() {
  std::uint64_t seen_commits = counters_.commits;
  auto last_write = std::chrono::steady_clock::now();
  bool truncated = false;
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    cv_.wait_for(lock, std::chrono::duration<double>(options_.checkpoint_interval_s),
                 [this] { return stopping_ || nudged_; });
    if (stopping_) break;
    nudged_ = false;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    if (counters_.commits != seen_commits) {
      seen_commits = counters_.commits;
      last_write = now;
      truncated = false;
    }
    const bool idle =
        !truncated && now - last_write >= std::chrono::duration<double>(options_.idle_checkpoint_s);
    if (idle) {
      truncated = Truncate();
    } else if (counters_.frames >= options_.checkpoint_frames / 2) {
      Passive();  // the bulk of the copying, off the writer's thread
    }
    lock.lock();
  }
}

void Checkpointer::Nudge(int frames) {
  if (frames < options_.checkpoint_frames / 2) return;
  {
    std::lock_guard lock(mutex_);
    if (nudged_) return;
    nudged_ = true;
  }
  cv_.notify_one();
}

void Checkpointer::Passive() {
  int log_frames = 0, done_frames = 0;
  // Once all frames are copied, the writer's next commit restarts the WAL from its beginning.
  if (sqlite3_wal_checkpoint_v2(db_->raw(), nullptr, SQLITE_CHECKPOINT_PASSIVE, &log_frames,
                                &done_frames) == SQLITE_OK &&
      done_frames > 0) {
    ++counters_.passive_checkpoints;
  }
}

bool Checkpointer::Truncate() {
  // BUSY (a reader or the writer is active) just means trying again on the next idle tick.
  const int rc =
      sqlite3_wal_checkpoint_v2(db_->raw(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  if (rc != SQLITE_OK) return false;
  ++counters_.truncate_checkpoints;
  counters_.frames = 0;
  return true;
}

}  // namespace cablessail::jobs
