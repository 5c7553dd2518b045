// Internal to jobs/store/: the job row's columns and how a row becomes a JobRecord, and the job
// states as SQL literals, in one place for every part of the store (queue, search, edits, sweeps,
// Slurm bookkeeping).
#pragma once

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// SELECT list of a job row, in ReadJob's order.
extern const char* const kJobColumns;
constexpr int kJobColumnCount = 29;
JobRecord ReadJob(const Statement& s);
// A state column's text as the enum; throws on a name no version of the schema wrote.
JobState StoredState(const std::string& text);
// The results columns StoredResultOf reads, for a results table aliased `r`.
inline constexpr const char* kStoredResultColumns =
    "r.result, r.artifact, r.artifact_bytes, r.artifact_sha256";
// Those four columns, from `first` on.
StoredResult StoredResultOf(const Statement& s, int first);
std::optional<JobRecord> SelectJob(Connection& db, const std::string& id, const Scope& scope);
// The job's rows in job_tags (the tag index) made `tags`.
void ReplaceTags(Connection& db, std::int64_t seq, const std::vector<std::string>& tags);

// A state as an SQL string literal ('queued'), from the state table, so SQL text names states
// through the enum. Literals rather than bound parameters: SQLite uses a partial index such as
// `WHERE state = 'succeeded'` only for a query whose text says so.
std::string SqlState(JobState state);
// "('succeeded', 'failed', 'cancelled')": a parenthesised list of them, for IN.
std::string SqlStates(std::initializer_list<JobState> states);

}  // namespace cablessail::jobs
