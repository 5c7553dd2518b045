// In-process counters of the job service rendered as Prometheus text exposition (format 0.0.4).
// The HTTP request series are the edge's (api/request_metrics.hpp); /metrics joins both.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>

#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// A histogram of one label set: `counts[i]` is (buckets[i-1], buckets[i]] (non-cumulative).
template <size_t N>
struct Histogram {
  std::array<std::uint64_t, N> counts{};
  std::uint64_t total = 0;
  double sum = 0.0;
  void Observe(const std::array<double, N>& buckets, double value) {
    for (size_t i = 0; i < N; ++i) {
      if (value <= buckets[i]) {
        ++counts[i];
        break;
      }
    }
    ++total;
    sum += value;
  }
  void Add(const Histogram& other) {
    for (size_t i = 0; i < N; ++i) counts[i] += other.counts[i];
    total += other.total;
    sum += other.sum;
  }
};

// Its _bucket (cumulative), _sum and _count lines; `labels` is `name="value",...` without braces.
template <size_t N>
void RenderHistogram(std::ostringstream& out, const std::string& name, const std::string& labels,
                     const std::array<double, N>& buckets, const Histogram<N>& h) {
  std::uint64_t cumulative = 0;
  for (size_t i = 0; i < N; ++i) {
    cumulative += h.counts[i];
    out << name << "_bucket{" << labels << ",le=\"" << buckets[i] << "\"} " << cumulative << "\n";
  }
  out << name << "_bucket{" << labels << ",le=\"+Inf\"} " << h.total << "\n";
  out << name << "_sum{" << labels << "} " << h.sum << "\n";
  out << name << "_count{" << labels << "} " << h.total << "\n";
}

class Metrics {
 public:
  void ObserveJob(const std::string& project, const std::string& kind,
                  const std::string& final_state, double seconds);
  // Jobs by state and the queue depth; `jobs_by_state` comes from the store at scrape time (the
  // store is the source of truth). With `project` the series carry its label (a project's own
  // view); without, they are the totals (an admin's).
  static std::string RenderJobGauges(const std::map<std::string, std::int64_t>& jobs_by_state,
                                     const std::optional<std::string>& project = std::nullopt);
  // The job duration histogram of the jobs this process finished: of every project summed, or of
  // `project` alone (labelled with it).
  std::string RenderJobDurations(const std::optional<std::string>& project = std::nullopt) const;

  // Job run times span milliseconds (a small fit) to hours (a long training): buckets to 4 h.
  static constexpr std::array<double, 20> kJobBuckets = {
      0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,  0.1,   0.25,   0.5,    1.0,
      2.5,   5.0,    10.0,  30.0, 60.0,  300.0, 900.0, 1800.0, 3600.0, 14400.0};

 private:
  mutable std::mutex mutex_;
  struct Key {
    std::string project, kind, state;
    bool operator<(const Key& o) const {
      return std::tie(project, kind, state) < std::tie(o.project, o.kind, o.state);
    }
  };
  std::map<Key, Histogram<kJobBuckets.size()>> job_durations_;
};

// Process metrics (Prometheus' standard process_* names) and build info, read from /proc/self.
std::string RenderProcessMetrics();
// The store's gauges: WAL size, checkpoints, disk full.
std::string RenderStoreStats(const StoreStats& stats);

// A label value escaped for the exposition format (backslash, quote, newline).
std::string EscapeLabel(const std::string& value);

}  // namespace cablessail::jobs
