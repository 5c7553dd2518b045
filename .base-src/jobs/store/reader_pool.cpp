#include "jobs/store/reader_pool.hpp"

namespace cablessail::jobs {

ReaderPool::ReaderPool(const std::string& path, int connections, std::int64_t mmap_bytes) {
  for (int i = 0; i < connections; ++i) {
    auto reader = std::make_unique<Connection>(path, true);
    reader->Exec("PRAGMA query_only=1");
    // In WAL mode every commit by the writer makes a reader drop its whole page cache at its next
    // read; mapped pages are read in place instead of copied back through pread each time.
    reader->Exec("PRAGMA mmap_size=" + std::to_string(mmap_bytes));
    idle_.push_back(std::move(reader));
  }
}

std::unique_ptr<Connection> ReaderPool::Take() {
  std::unique_lock lock(mutex_);
  cv_.wait(lock, [this] { return !idle_.empty(); });
  auto db = std::move(idle_.back());
  idle_.pop_back();
  return db;
}

void ReaderPool::GiveBack(std::unique_ptr<Connection> db) {
  {
    std::lock_guard lock(mutex_);
    idle_.push_back(std::move(db));
  }
  cv_.notify_one();
}

}  // namespace cablessail::jobs
