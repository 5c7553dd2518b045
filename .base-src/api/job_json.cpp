#include "api/job_json.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string_view>

namespace cablessail::api {
namespace {

using json = nlohmann::json;
using jobs::JobRecord;
using jobs::JobState;

json ParseOrNull(const std::optional<std::string>& text) {
  return text ? json::parse(*text) : json(nullptr);
}

json OptString(const std::optional<std::string>& s) { return s ? json(*s) : json(nullptr); }

// The phase a kind last reported (the queued state's name before a worker has it); null if it never
// reported.
json LivePhase(const JobRecord& job) {
  if (job.state == JobState::kQueued) return jobs::StateName(JobState::kQueued);
  if (!job.live) return nullptr;
  const json live = json::parse(*job.live);
  return live.value("phase", "");
}

// The kind's live numbers (phase removed), or null.
json LiveNumbers(const JobRecord& job) {
  if (job.state == JobState::kQueued || !job.live) return nullptr;
  json live = json::parse(*job.live);
  live.erase("phase");
  return live;
}

// Seconds left for a running job, extrapolated from its measured rate so far (elapsed time over
// progress made); null while nothing is measured yet or once the job is not running.
json EtaSeconds(const JobRecord& job) {
  if (job.state != JobState::kRunning || !job.started_at || job.progress <= 0.0 ||
      job.progress > 1.0)
    return nullptr;
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(job.started_at->c_str(), "%d-%d-%dT%d:%d:%d.%dZ", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) < 6)
    return nullptr;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const double started = static_cast<double>(timegm(&tm)) + ms / 1000.0;
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const double elapsed = std::max(0.0, now - started);
  return std::round(elapsed * (1.0 - job.progress) / job.progress * 10.0) / 10.0;
}

json JobToJson(const JobRecord& job, bool with_spec) {
  return {{"id", job.id},
          {"kind", job.kind},
          {"state", jobs::StateName(job.state)},
          {"progress", job.progress},
          {"eta_s", EtaSeconds(job)},
          {"phase", LivePhase(job)},
          {"live", LiveNumbers(job)},
          {"spec", with_spec ? json::parse(job.spec) : json(nullptr)},
          {"spec_hash", job.spec_hash},
          {"engine_version", job.engine_version},
          {"created_at", job.created_at},
          {"started_at", OptString(job.started_at)},
          {"finished_at", OptString(job.finished_at)},
          {"attempt", job.attempt},
          {"cancel_requested", job.cancel_requested},
          {"error", ParseOrNull(job.error)},
          {"name", OptString(job.name)},
          {"tags", json::parse(job.tags)},
          {"project", job.project},
          {"created_by", job.created_by},
          {"note", OptString(job.note)},
          {"sweep_id", OptString(job.sweep_id)},
          {"sweep_index", job.sweep_index >= 0 ? json(job.sweep_index) : json(nullptr)},
          {"reused_from", OptString(job.reused_from)},
          {"executor", job.executor},
          {"slurm_job_id", OptString(job.slurm_job_id)},
          {"links",
           {{"self", "/v1/jobs/" + job.id},
            {"result", "/v1/jobs/" + job.id + "/result"},
            {"cancel", "/v1/jobs/" + job.id + "/cancel"},
            {"request", "/v1/jobs/" + job.id + "/request"}}}};
}

}  // namespace

std::string JobJsonText(const JobRecord& job, bool summary) {
  json j = JobToJson(job, /*with_spec=*/false);
  if (summary) {
    j.erase("spec");
    return j.dump();
  }
  std::string text = j.dump();
  // Keys are sorted and strings escaped, so the first "spec":null is the key, not string content.
  constexpr std::string_view kPlaceholder = "\"spec\":null";
  const auto at = text.find(kPlaceholder);
  text.replace(at, kPlaceholder.size(), "\"spec\":" + job.spec);
  return text;
}

}  // namespace cablessail::api

namespace cablessail::api {

std::string JobETag(const std::string& id, std::int64_t version) {
  return "\"" + id + "." + std::to_string(version) + "\"";
}

std::int64_t VersionInJobETag(const std::string& id, const std::string& tag) {
  const std::string prefix = "\"" + id + ".";
  if (tag.rfind(prefix, 0) != 0 || tag.size() < prefix.size() + 2 || tag.back() != '"') return -1;
  try {
    return std::stoll(tag.substr(prefix.size(), tag.size() - prefix.size() - 1));
  } catch (const std::exception&) {
    return -1;
  }
}

nlohmann::json StateNamesJson() {
  nlohmann::json names = nlohmann::json::array();
  for (const auto state : jobs::kJobStates) names.push_back(jobs::StateName(state));
  return names;
}

}  // namespace cablessail::api
