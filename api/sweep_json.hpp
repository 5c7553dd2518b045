// The sweep resource as the API shows it: definition, counts, state, progress, ETA and links.
#pragma once

#include <nlohmann/json.hpp>

#include "jobs/store/store.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::api {

// `parallel`: how many children can run at once on this server (for the ETA).
nlohmann::json SweepToJson(const jobs::SweepRecord& sweep, int parallel);

}  // namespace cablessail::api
