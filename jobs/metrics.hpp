// In-process counters rendered as Prometheus text exposition (format 0.0.4).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "jobs/store.hpp"

namespace cablessail::jobs {

class Metrics {
 public:
  void ObserveRequest(const std::string& route, const std::string& method, int status);
  void ObserveJob(const std::string& kind, const std::string& final_state, double seconds);
  // `jobs_by_state` comes from the store at scrape time (the store is the source of truth).
  std::string Render(const std::map<std::string, std::int64_t>& jobs_by_state) const;

 private:
  static constexpr std::array<double, 12> kBuckets = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                      0.1,   0.25,   0.5,   1.0,  5.0,   30.0};
  struct Histogram {
    std::array<std::uint64_t, kBuckets.size()> counts{};
    std::uint64_t total = 0;
    double sum = 0.0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::pair<std::string, std::string>, Histogram> job_durations_;
};

// The store's gauges: WAL size, checkpoints, disk full.
std::string RenderStoreStats(const StoreStats& stats);

// A label value escaped for the exposition format (backslash, quote, newline).
std::string EscapeLabel(const std::string& value);

}  // namespace cablessail::jobs
