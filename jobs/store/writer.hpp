// Internal to jobs/store/: the one connection that writes, its thread and the group commit.
// Every write is an operation queued here; the thread commits whatever is queued in one
// transaction, a savepoint per operation so one failing operation rolls back alone.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// kDurable: committed with the configured synchronous mode (FULL by default: on disk before
// Write returns). kRecoverable: a worker's claim, heartbeat or finish, which a power loss may
// undo without losing anything (an unclaimed job is claimed again; a lost finish leaves the job
// running until its lease expires and it is rerun): committed with synchronous=NORMAL, no
// fsync, when its batch holds only such writes. Either is safe across a process crash (WAL).
enum class Durability { kDurable, kRecoverable };

// What the writer and the checkpointer count (Store::Stats reads them).
struct WalCounters {
  std::atomic<int> frames{0};             // in the WAL after the last commit that wrote any
  std::atomic<std::uint64_t> commits{0};  // commits that wrote WAL frames
  std::atomic<std::uint64_t> full_commits{0}, normal_commits{0};
  std::atomic<std::uint64_t> passive_checkpoints{0}, truncate_checkpoints{0};
  // A write failed for want of space. Cleared by a batch that holds a durable write and committed
  // WAL frames (a claim, heartbeat or the reaper's no-op commit may fit in space the WAL already
  // has while a new job cannot), or by Store once free space is back (Store::disk_full).
  std::atomic<bool> disk_full{false};
};

// Creates the database file 0600 before SQLite opens it: its -wal and -shm files copy the main
// file's mode, so job specs and results are readable by the service's user only.
void CreatePrivateFile(const std::string& path);

class Writer {
 public:
  using Op = std::function<void(Connection&)>;

  // Opens the database (WAL, foreign keys, no auto-checkpoint, the WAL size limit) without
  // starting the thread, so the caller can migrate and read on db() first.
  Writer(const std::string& path, const StoreOptions& options);
  ~Writer();  // Stop()
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Before Start() only: the writer's connection (migrations, start-up reads).
  Connection& db() { return *db_; }
  // Before Start() only: told the WAL's frame count after each commit that wrote frames (on the
  // writer's thread, inside the commit: it must be quick and must not use the store).
  void OnWalFrames(std::function<void(int frames)> listener) {
    wal_listener_ = std::move(listener);
  }
  void Start();
  // Commits what is queued, then joins the thread; later writes throw.
  void Stop();

  void Write(Op op, Durability durability = Durability::kDurable) {
    Submit(std::move(op), durability).get();  // rethrows the op's exception
  }
  // Queues `op`; the future is ready once its batch committed (or holds the op's error).
  std::future<void> Submit(Op op, Durability durability);

  WalCounters& counters() { return counters_; }
  const WalCounters& counters() const { return counters_; }

 private:
  struct Pending {
    Op op;
    Durability durability;
    std::promise<void> done;
  };
  void Loop();
  // One transaction for the batch; fills `failures` (one per op) and says whether the disk was
  // full.
  bool Commit(std::deque<Pending>& batch, std::vector<std::exception_ptr>& failures);
  // Sets the connection's synchronous mode for the next batch (outside a transaction).
  void SetBatchDurability(bool durable);
  // Past the frame threshold, copies what the background checkpoint has not (between batches).
  void CheckpointIfFull();

  const StoreOptions options_;
  std::unique_ptr<Connection> db_;
  WalCounters counters_;
  std::optional<bool> synchronous_full_;  // the connection's synchronous mode
  std::function<void(int)> wal_listener_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Pending> pending_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace cablessail::jobs
