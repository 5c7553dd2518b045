// Internal to jobs/store/: the queue's SQL over the writer's connection — submit, claim (with the
// claim-ahead rule), heartbeat, finish (conditional on the lease), cancel and the lease reaper.
// The Store facade runs each in a write of the right durability.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// A new queued job, or (same idempotency key) the existing one or a key conflict.
InsertOutcome InsertJobIn(Connection& db, const NewJob& job);
// Claims the oldest claimable job for `owner` with a lease.
std::optional<JobRecord> ClaimIn(Connection& db, const std::string& owner, double lease_s);
// Claims up to `max_claims` jobs for `owner` in this transaction, oldest first; min_claimable
// n > 1 takes at most one n-th of those queued (none while fewer than n are). on_claim is told of
// each as it is claimed.
std::vector<JobRecord> ClaimBatchIn(Connection& db, const std::string& owner, double lease_s,
                                    int max_claims, int min_claimable,
                                    const std::function<void(const JobRecord&)>& on_claim);
// Renews the leases `owner` holds (except those in `check_only`, only read); returns the ids whose
// cancellation was requested.
std::vector<std::string> HeartbeatIn(Connection& db, const std::string& owner,
                                     const std::map<std::string, double>& progress, double lease_s,
                                     const std::map<std::string, std::string>& live,
                                     const std::set<std::string>& check_only = {});
// Finishes (or requeues) a running job held by `owner`, with its result, its result_numbers and
// its collected columns; false if the lease was lost. (Also the Slurm ingest's finish.)
bool FinishIn(Connection& db, const Store::Finish& f, const std::string& owner);
CancelOutcome RequestCancelIn(Connection& db, const std::string& id, const Scope& scope,
                              const std::optional<std::string>& owner, const std::string& actor);
// Expired leases back to queued, or failed as worker_lost after max_attempts: {requeued, failed}.
std::pair<int, int> RecoverExpiredIn(Connection& db, int max_attempts);
// A result's numeric leaves reached through object keys, by JSON pointer.
Store::ResultNumbers ResultNumbersOf(const nlohmann::json& result);

}  // namespace cablessail::jobs
