// In-process counters rendered as Prometheus text exposition (format 0.0.4).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "jobs/store/store.hpp"

namespace cablessail::jobs {

class Metrics {
 public:
  // `seconds`: time from the request's dispatch to its response being ready.
  void ObserveRequest(const std::string& route, const std::string& method, int status,
                      double seconds = 0.0);
  void ObserveJob(const std::string& kind, const std::string& final_state, double seconds);
  // `jobs_by_state` comes from the store at scrape time (the store is the source of truth).
  std::string Render(const std::map<std::string, std::int64_t>& jobs_by_state) const;

  // Job run times span milliseconds (a small fit) to hours (a long training): buckets to 4 h.
  static constexpr std::array<double, 20> kJobBuckets = {
      0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,  0.1,   0.25,   0.5,    1.0,
      2.5,   5.0,    10.0,  30.0, 60.0,  300.0, 900.0, 1800.0, 3600.0, 14400.0};
  // Request latencies: 100 µs to 10 s.
  static constexpr std::array<double, 14> kRequestBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 1.0, 2.5, 10.0};

 private:
  template <size_t N>
  struct Histogram {
    std::array<std::uint64_t, N> counts{};  // non-cumulative: counts[i] is (bucket[i-1], bucket[i]]
    std::uint64_t total = 0;
    double sum = 0.0;
    void Observe(const std::array<double, N>& buckets, double value);
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::pair<std::string, std::string>, Histogram<kRequestBuckets.size()>> latencies_;
  std::map<std::pair<std::string, std::string>, Histogram<kJobBuckets.size()>> job_durations_;
};

// Process metrics (Prometheus' standard process_* names) and build info, read from /proc/self.
std::string RenderProcessMetrics();
// The store's gauges: WAL size, checkpoints, disk full.
std::string RenderStoreStats(const StoreStats& stats);

// A label value escaped for the exposition format (backslash, quote, newline).
std::string EscapeLabel(const std::string& value);

}  // namespace cablessail::jobs
