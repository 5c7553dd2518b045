// Internal to the store's translation units (store.cpp, sweep_store.cpp): the job row's columns
// and how a row becomes a JobRecord, in one place.
#pragma once

#include <optional>
#include <string>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// SELECT list of a job row, in ReadJob's order.
extern const char* const kJobColumns;
constexpr int kJobColumnCount = 29;
// Finishes a running job held by `owner` (store.cpp; also used by the Slurm executor's ingest).
bool FinishIn(Connection& db, const Store::Finish& f, const std::string& owner);
JobRecord ReadJob(const Statement& s);
// A state column's text as the enum; throws on a name no version of the schema wrote.
JobState StoredState(const std::string& text);
// The results columns StoredResultOf reads, for a results table aliased `r`.
inline constexpr const char* kStoredResultColumns =
    "r.result, r.artifact, r.artifact_bytes, r.artifact_sha256";
// Those four columns, from `first` on.
StoredResult StoredResultOf(const Statement& s, int first);
std::optional<JobRecord> SelectJob(Connection& db, const std::string& id, const Scope& scope);

}  // namespace cablessail::jobs
