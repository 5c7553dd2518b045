// A small team of threads owned by one job, for engine loops that take an injected ParallelFor
// (engine/nn). The calling thread works too, so ThreadTeam(1) runs everything inline. Indices are
// dealt out dynamically; each body writes only its own slot, so which thread ran an index never
// changes a result. The first exception thrown by a body is rethrown by For() once all are done.
// Header-only so engine benchmarks can use the same team without linking the jobs library.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cablessail::jobs {

class ThreadTeam {
 public:
  explicit ThreadTeam(int threads) {
    for (int i = 1; i < std::max(1, threads); ++i) helpers_.emplace_back([this] { Loop(); });
  }
  ~ThreadTeam() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : helpers_) t.join();
  }
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  void For(int count, const std::function<void(int)>& body) {
    if (count <= 0) return;
    if (helpers_.empty() || count == 1) {
      for (int i = 0; i < count; ++i) body(i);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      body_ = &body;
      count_ = count;
      next_.store(0);
      busy_ = static_cast<int>(helpers_.size());
      error_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    Work(body, count);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return busy_ == 0; });
    body_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

  // As engine::nn::ParallelFor; the team must outlive the returned function's use.
  std::function<void(int, const std::function<void(int)>&)> AsParallelFor() {
    return [this](int count, const std::function<void(int)>& body) { For(count, body); };
  }

 private:
  void Work(const std::function<void(int)>& body, int count) {
    for (int i = next_.fetch_add(1); i < count; i = next_.fetch_add(1)) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
    }
  }

  void Loop() {
    unsigned long seen = 0;
    for (;;) {
      const std::function<void(int)>* body;
      int count;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        body = body_;
        count = count_;
      }
      Work(*body, count);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (--busy_ == 0) done_.notify_one();
      }
    }
  }

  std::vector<std::thread> helpers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(int)>* body_ = nullptr;
  int count_ = 0;
  int busy_ = 0;
  std::atomic<int> next_{0};
  unsigned long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace cablessail::jobs
