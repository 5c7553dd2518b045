#include "jobs/queue/metrics.hpp"

#include <dirent.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

#include "jobs/core/job_state.hpp"
#include "jobs/core/kind.hpp"

namespace cablessail::jobs {

namespace {

// One field of /proc/self/status ("VmRSS:   1234 kB" → 1234), or -1.
long long StatusField(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoll(line.substr(field.size() + 1));
  }
  return -1;
}

int OpenFds() {
  DIR* dir = opendir("/proc/self/fd");
  if (dir == nullptr) return -1;
  int n = 0;
  while (const dirent* e = readdir(dir)) {
    if (e->d_name[0] != '.') ++n;
  }
  closedir(dir);
  return n - 1;  // the directory stream's own descriptor
}

// utime + stime (fields 14, 15 of /proc/self/stat) in seconds, and the start time (field 22).
std::pair<double, double> CpuAndStart() {
  std::ifstream in("/proc/self/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return {-1, -1};
  std::istringstream fields(text.substr(close + 2));
  std::vector<std::string> f((std::istream_iterator<std::string>(fields)), {});
  if (f.size() < 20) return {-1, -1};
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  const double cpu = (std::stod(f[11]) + std::stod(f[12])) / tick;  // fields 14, 15
  std::ifstream uptime_in("/proc/stat");
  std::string line;
  double boot = 0;
  while (std::getline(uptime_in, line)) {
    if (line.rfind("btime ", 0) == 0) boot = std::stod(line.substr(6));
  }
  return {cpu, boot + std::stod(f[19]) / tick};  // field 22
}

}  // namespace

void Metrics::ObserveJob(const std::string& kind, const std::string& final_state, double seconds) {
  std::lock_guard lock(mutex_);
  job_durations_[{kind, final_state}].Observe(kJobBuckets, seconds);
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
      << "# HELP cablessail_store_commits_total Write transactions by SQLite synchronous mode "
         "(full: fsynced before acknowledging; normal: workers' claims, heartbeats, finishes).\n"
         "# TYPE cablessail_store_commits_total counter\n"
         "cablessail_store_commits_total{synchronous=\"full\"} "
      << stats.full_commits << "\ncablessail_store_commits_total{synchronous=\"normal\"} "
      << stats.normal_commits << "\n"
      << "# HELP cablessail_disk_full 1 while the database cannot be written for want of space.\n"
         "# TYPE cablessail_disk_full gauge\ncablessail_disk_full "
      << (stats.disk_full ? 1 : 0) << "\n";
  return out.str();
}

std::string Metrics::RenderJobGauges(const std::map<std::string, std::int64_t>& jobs_by_state) {
  std::ostringstream out;
  out << "# HELP cablessail_jobs Jobs in the store by state.\n# TYPE cablessail_jobs gauge\n";
  for (const auto& [state, count] : jobs_by_state) {
    out << "cablessail_jobs{state=\"" << state << "\"} " << count << "\n";
  }
  const auto queued = jobs_by_state.find(std::string(StateName(JobState::kQueued)));
  out << "# HELP cablessail_queue_depth Jobs waiting for a worker.\n"
         "# TYPE cablessail_queue_depth gauge\ncablessail_queue_depth "
      << (queued == jobs_by_state.end() ? 0 : queued->second) << "\n";
  return out.str();
}

std::string Metrics::RenderJobDurations() const {
  std::ostringstream out;
  std::lock_guard lock(mutex_);
  out << "# HELP cablessail_job_duration_seconds Run time of jobs finished by this process.\n"
         "# TYPE cablessail_job_duration_seconds histogram\n";
  for (const auto& [key, h] : job_durations_) {
    RenderHistogram(out, "cablessail_job_duration_seconds",
                    "kind=\"" + key.first + "\",state=\"" + key.second + "\"", kJobBuckets, h);
  }
  return out.str();
}

std::string RenderProcessMetrics() {
  std::ostringstream out;
  const auto [cpu, start] = CpuAndStart();
  out << "# HELP process_resident_memory_bytes Resident memory size in bytes.\n"
         "# TYPE process_resident_memory_bytes gauge\nprocess_resident_memory_bytes "
      << StatusField("VmRSS") * 1024 << "\n"
      << "# HELP process_virtual_memory_bytes Virtual memory size in bytes.\n"
         "# TYPE process_virtual_memory_bytes gauge\nprocess_virtual_memory_bytes "
      << StatusField("VmSize") * 1024 << "\n"
      << "# HELP process_open_fds Number of open file descriptors.\n"
         "# TYPE process_open_fds gauge\nprocess_open_fds "
      << OpenFds() << "\n"
      << "# HELP process_max_fds Maximum number of open file descriptors.\n"
         "# TYPE process_max_fds gauge\nprocess_max_fds "
      << sysconf(_SC_OPEN_MAX) << "\n"
      << "# HELP process_threads Number of OS threads in the process.\n"
         "# TYPE process_threads gauge\nprocess_threads "
      << StatusField("Threads") << "\n"
      << "# HELP process_cpu_seconds_total Total user and system CPU time spent in seconds.\n"
         "# TYPE process_cpu_seconds_total counter\nprocess_cpu_seconds_total "
      << cpu << "\n"
      << "# HELP process_start_time_seconds Start time of the process since the Unix epoch.\n"
         "# TYPE process_start_time_seconds gauge\nprocess_start_time_seconds "
      << static_cast<long long>(start) << "\n"
      << "# HELP cablessail_build_info Build of this process (value is always 1).\n"
         "# TYPE cablessail_build_info gauge\ncablessail_build_info{version=\""
      << EngineVersion() << "\",compiler=\"" << __VERSION__ << "\",cplusplus=\"" << __cplusplus
      << "\"} 1\n";
  return out.str();
}

}  // namespace cablessail::jobs
