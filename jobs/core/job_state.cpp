#include "jobs/core/job_state.hpp"

namespace cablessail::jobs {

std::string_view StateName(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kSucceeded:
      return "succeeded";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
  }
  return "failed";  // unreachable: every enumerator is named above
}

std::optional<JobState> ParseState(std::string_view name) {
  for (JobState s : kJobStates) {
    if (StateName(s) == name) return s;
  }
  return std::nullopt;
}

std::string StateNames() {
  std::string out;
  for (JobState s : kJobStates) (out += out.empty() ? "" : ", ") += StateName(s);
  return out;
}

}  // namespace cablessail::jobs
