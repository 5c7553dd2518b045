// Internal to jobs/store/: the checkpointer thread. wal_autocheckpoint is off, so a burst of
// submissions never waits for the WAL to be copied back into the database; this thread copies it
// on its own connection (README "Design": checkpoints).
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"
#include "jobs/store/writer.hpp"

namespace cablessail::jobs {

class Checkpointer {
 public:
  // Opens its connection (after the migrations: it must see the schema); `counters` is the
  // writer's, which outlives this.
  Checkpointer(const std::string& path, const StoreOptions& options, WalCounters& counters);
  ~Checkpointer();  // Stop()
  Checkpointer(const Checkpointer&) = delete;
  Checkpointer& operator=(const Checkpointer&) = delete;

  void Start();
  void Stop();
  // Copies every frame and truncates the WAL to zero bytes; false when a reader or the writer
  // was active (BUSY).
  bool Truncate();
  // The writer's commit left `frames` in the WAL: from half the threshold on, the checkpointer
  // copies them now rather than at its next tick, so the writer's own copy between batches
  // (Writer::CheckpointIfFull) finds only the last few frames left (cheap; any thread).
  void Nudge(int frames);

 private:
  void Loop();
  // PASSIVE: never blocks the writer or readers; copies what no reader still needs.
  void Passive();

  const StoreOptions options_;
  WalCounters& counters_;
  std::unique_ptr<Connection> db_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool nudged_ = false;
  std::thread thread_;
};

}  // namespace cablessail::jobs
