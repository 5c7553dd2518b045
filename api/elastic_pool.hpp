// The HTTP server's task queue: one thread per connection being served, started on demand up to a
// cap and retired after 30 s without work. httplib's fixed pool (64 threads) let 64 slow or idle
// connections starve everyone else, /healthz included; here a slow client holds only its own
// thread. Past the cap, connections wait in the queue. (Per-client limits and request deadlines
// need the proxy in deploy/nginx; slow request heads are bounded in api/head_guard.hpp.)
// Retiring threads give the heap back to the system: glibc keeps freed memory in its arenas
// (issue 27 saw ~450 MB stay after 4,200 connections; docs/operations.md has RSS measured here).
#pragma once

#include <httplib.h>
#include <malloc.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

namespace cablessail::api {

class ElasticPool final : public httplib::TaskQueue {
 public:
  explicit ElasticPool(size_t max_threads) : max_threads_(max_threads) {}
  ~ElasticPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(fn));
    if (queue_.size() > idle_ && threads_ < max_threads_) {
      ++threads_;
      std::thread([this] { Work(); }).detach();
    }
    work_.notify_one();
  }

  void shutdown() override {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    work_.notify_all();
    done_.wait(lock, [this] { return threads_ == 0; });
  }

 private:
  void Work() {
    std::unique_lock lock(mutex_);
    for (;;) {
      ++idle_;
      const bool ready = work_.wait_for(lock, std::chrono::seconds(30),
                                        [this] { return stopping_ || !queue_.empty(); });
      --idle_;
      if (queue_.empty() && (!ready || stopping_)) break;  // idle too long, or shutting down
      auto fn = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      fn();
      lock.lock();
    }
    // At most one trim a second while a crowd retires, and always when the last thread goes.
    const auto now = std::chrono::steady_clock::now();
    const bool trim = threads_ == 1 || now - last_trim_ >= std::chrono::seconds(1);
    if (trim) last_trim_ = now;
    lock.unlock();
    if (trim) malloc_trim(0);
    lock.lock();
    // shutdown() returns only after this thread has released the mutex for the last time.
    if (--threads_ == 0) done_.notify_all();
  }

  const size_t max_threads_;
  std::mutex mutex_;
  std::condition_variable work_, done_;
  std::deque<std::function<void()>> queue_;
  size_t threads_ = 0, idle_ = 0;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point last_trim_{};
};

}  // namespace cablessail::api
