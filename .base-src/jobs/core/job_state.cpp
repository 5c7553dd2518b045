#include "jobs/core/job_state.hpp"

namespace cablessail::jobs {

std::string_view StateName(JobState state) { return kJobStateNames.Name(state); }

std::optional<JobState> ParseState(std::string_view name) { return kJobStateNames.Parse(name); }

std::string StateNames() { return kJobStateNames.Names(); }

}  // namespace cablessail::jobs
