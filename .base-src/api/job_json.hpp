// The job resource as the API shows it (without the result): state, progress, ETA, phase and
// live numbers, the spec, provenance and links.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "jobs/store/store.hpp"

namespace cablessail::api {

// Serialised, with the stored canonical spec text spliced in rather than parsed and dumped again
// (the hot path of GET /v1/jobs/{id} and of listings). view=summary (`summary`) leaves the spec
// out (list pages are mostly specs otherwise).
std::string JobJsonText(const jobs::JobRecord& job, bool summary = false);

// The job resource's ETag, "<id>.<version>" quoted: the one place it is made (GET, 304, PATCH's
// 412 and If-Match all use it). The version grows with every stored change of the job.
std::string JobETag(const std::string& id, std::int64_t version);
inline std::string JobETag(const jobs::JobRecord& job) { return JobETag(job.id, job.version); }
// The version an If-Match value names for job `id`; -1 (never matches) when it is not that job's
// ETag.
std::int64_t VersionInJobETag(const std::string& id, const std::string& etag);

// The job states' names in the enum's order (the OpenAPI enums).
nlohmann::json StateNamesJson();

}  // namespace cablessail::api
