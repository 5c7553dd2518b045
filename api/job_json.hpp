// The job resource as the API shows it (without the result): state, progress, ETA, phase and
// live numbers, the spec, provenance and links.
#pragma once

#include <string>

#include "jobs/store/store.hpp"

namespace cablessail::api {

// Serialised, with the stored canonical spec text spliced in rather than parsed and dumped again
// (the hot path of GET /v1/jobs/{id} and of listings). view=summary (`summary`) leaves the spec
// out (list pages are mostly specs otherwise).
std::string JobJsonText(const jobs::JobRecord& job, bool summary = false);

}  // namespace cablessail::api
