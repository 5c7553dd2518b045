// Internal to jobs/store/: the read-only WAL connections reads borrow, so a read never waits for
// the writer.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "jobs/store/sqlite.hpp"

namespace cablessail::jobs {

class ReaderPool {
 public:
  ReaderPool(const std::string& path, int connections, std::int64_t mmap_bytes);
  // An idle connection (waits for one); give it back with GiveBack.
  std::unique_ptr<Connection> Take();
  void GiveBack(std::unique_ptr<Connection> db);

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::unique_ptr<Connection>> idle_;
};

}  // namespace cablessail::jobs
