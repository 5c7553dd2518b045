#include "jobs/metrics.hpp"

#include <sstream>

namespace cablessail::jobs {

void Metrics::ObserveRequest(const std::string& route, const std::string& method, int status) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, method, status}];
}

void Metrics::ObserveJob(const std::string& kind, const std::string& final_state, double seconds) {
  std::lock_guard lock(mutex_);
  auto& h = job_durations_[{kind, final_state}];
  for (size_t i = 0; i < kBuckets.size(); ++i) {
    if (seconds <= kBuckets[i]) ++h.counts[i];
  }
  ++h.total;
  h.sum += seconds;
}

std::string EscapeLabel(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\' || c == '"') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out;
}

std::string RenderStoreStats(const StoreStats& stats) {
  std::ostringstream out;
  out << "# HELP cablessail_wal_bytes Size of the SQLite write-ahead log file.\n"
         "# TYPE cablessail_wal_bytes gauge\ncablessail_wal_bytes "
      << stats.wal_bytes << "\n"
      << "# HELP cablessail_wal_checkpoints_total Checkpoints that copied WAL frames, by mode.\n"
         "# TYPE cablessail_wal_checkpoints_total counter\n"
         "cablessail_wal_checkpoints_total{mode=\"passive\"} "
      << stats.passive_checkpoints << "\ncablessail_wal_checkpoints_total{mode=\"truncate\"} "
      << stats.truncate_checkpoints << "\n"
      << "# HELP cablessail_disk_full 1 while the database cannot be written for want of space.\n"
         "# TYPE cablessail_disk_full gauge\ncablessail_disk_full "
      << (stats.disk_full ? 1 : 0) << "\n";
  return out.str();
}

std::string Metrics::Render(const std::map<std::string, std::int64_t>& jobs_by_state) const {
  std::ostringstream out;
  out << "# HELP cablessail_jobs Jobs in the store by state.\n# TYPE cablessail_jobs gauge\n";
  for (const auto& [state, count] : jobs_by_state) {
    out << "cablessail_jobs{state=\"" << state << "\"} " << count << "\n";
  }
  const auto queued = jobs_by_state.find("queued");
  out << "# HELP cablessail_queue_depth Jobs waiting for a worker.\n"
         "# TYPE cablessail_queue_depth gauge\ncablessail_queue_depth "
      << (queued == jobs_by_state.end() ? 0 : queued->second) << "\n";
  std::lock_guard lock(mutex_);
  out << "# HELP cablessail_http_requests_total HTTP requests by route template and status.\n"
         "# TYPE cablessail_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    const auto& [route, method, status] = key;
    out << "cablessail_http_requests_total{route=\"" << EscapeLabel(route) << "\",method=\""
        << EscapeLabel(method) << "\",status=\"" << status << "\"} " << count << "\n";
  }
  out << "# HELP cablessail_job_duration_seconds Run time of jobs finished by this process.\n"
         "# TYPE cablessail_job_duration_seconds histogram\n";
  for (const auto& [key, h] : job_durations_) {
    const std::string labels = "kind=\"" + key.first + "\",state=\"" + key.second + "\"";
    for (size_t i = 0; i < kBuckets.size(); ++i) {
      out << "cablessail_job_duration_seconds_bucket{" << labels << ",le=\"" << kBuckets[i]
          << "\"} " << h.counts[i] << "\n";
    }
    out << "cablessail_job_duration_seconds_bucket{" << labels << ",le=\"+Inf\"} " << h.total
        << "\n";
    out << "cablessail_job_duration_seconds_sum{" << labels << "} " << h.sum << "\n";
    out << "cablessail_job_duration_seconds_count{" << labels << "} " << h.total << "\n";
  }
  return out.str();
}

}  // namespace cablessail::jobs
