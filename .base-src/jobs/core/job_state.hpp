// A job's state: one enum, one table of the names the API, the database and the CLI use.
//   queued → running → succeeded | failed | cancelled   (running → queued on requeue)
#pragma once

#include <array>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "engine/common/named_enum.hpp"

namespace cablessail::jobs {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

// The names the API, the database (see the CHECK of the jobs table) and the CLI use.
inline constexpr engine::NamedEnum<JobState, 5> kJobStateNames({{
    {JobState::kQueued, "queued"},
    {JobState::kRunning, "running"},
    {JobState::kSucceeded, "succeeded"},
    {JobState::kFailed, "failed"},
    {JobState::kCancelled, "cancelled"},
}});
static_assert(kJobStateNames.IsDense(), "every JobState named, in declaration order");

inline constexpr std::array<JobState, 5> kJobStates = kJobStateNames.Values();

// "queued", "running", "succeeded", "failed", "cancelled".
std::string_view StateName(JobState state);
// The state of a name; nullopt for anything else.
std::optional<JobState> ParseState(std::string_view name);
// "queued, running, succeeded, failed, cancelled": for messages naming the allowed values.
std::string StateNames();
// Queued or running: it may still change, and has no result yet.
constexpr bool IsLive(JobState state) {
  return state == JobState::kQueued || state == JobState::kRunning;
}

// In JSON a state is its name (nlohmann would write an enum as its number).
inline void to_json(nlohmann::json& j, JobState state) { j = StateName(state); }

inline std::ostream& operator<<(std::ostream& out, JobState state) {
  return out << StateName(state);
}

}  // namespace cablessail::jobs
