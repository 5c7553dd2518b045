// Comparing and exporting runs (GET /v1/compare, /v1/jobs/{id}/result?table=, /request). Pure
// JSON work over stored jobs; api/ only fetches the jobs and picks the media type.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "jobs/core/csv.hpp"  // TableToCsv, for the callers of CompareJobs
#include "jobs/core/problem.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// {ids, kinds, spec_differences: [{pointer, values: [per job, null where absent]}],
//  key_results: [{name, pointer, values: [...]}], same_spec_hash}. `results` aligns with `jobs`
// (nullopt for a job without a result). Arrays of scalars compare as one value.
json CompareJobs(const std::vector<JobRecord>& jobs,
                 const std::vector<std::optional<json>>& results);

// The key numbers of a result by kind (mission_check: required tension, stroke, deflection,
// twist, thrust loss, binding case, outcome; other kinds: the result's top-level scalars).
std::vector<std::pair<std::string, json>> KeyResults(const std::string& kind, const json& result);

// The request that reproduces a job: {kind, spec, name?, tags?}, accepted by POST /v1/jobs and
// `cablessail run`.
json JobRequestJson(const JobRecord& job);

}  // namespace cablessail::jobs
