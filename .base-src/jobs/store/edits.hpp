// Internal to jobs/store/: the writes that edit or delete stored jobs.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// PATCH: name, note, tags; owner: when set, only that creator's job may change.
PatchOutcome UpdateJobIn(Connection& db, const std::string& id, const Scope& scope,
                         const JobPatch& patch, std::optional<std::int64_t> if_version,
                         const std::optional<std::string>& owner, const std::string& actor);
// Deletes the finished jobs `o` selects, appending their ids and the artifact files their results
// had (to remove once the deletion committed).
void PurgeIn(Connection& db, const PurgeOptions& o, std::vector<std::string>& ids,
             std::vector<std::string>& artifact_files);

}  // namespace cablessail::jobs
