// Internal to jobs/store/: reads over a reader's connection — the job listing, a job's stored
// result, counts by state.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// One page of jobs. Ordered by an indexed result number, numbers come first in the chosen
// direction, then the jobs whose value there is not a number, then those without one. Throws
// SqliteError on a filter SQLite rejects.
std::vector<JobRecord> ListJobsIn(Connection& db, const ListFilter& filter);
// Where a job's result is (a reused sweep child's is its source job's).
std::optional<StoredResult> SelectStoredResult(Connection& db, const std::string& id,
                                               const Scope& scope);
// Every state's count, those with no job at 0.
std::map<std::string, std::int64_t> CountByStateIn(Connection& db, const Scope& scope);

}  // namespace cablessail::jobs
