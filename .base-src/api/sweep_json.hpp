// The sweep resource as the API shows it: definition, counts, state, progress, ETA and links.
#pragma once

#include <nlohmann/json.hpp>

#include "jobs/store/store.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::api {

// `parallel`: how many children can run at once on this server (for the ETA).
nlohmann::json SweepToJson(const jobs::SweepRecord& sweep, int parallel);

// A sweep's table as CSV (jobs/core/csv.hpp): the rows jobs::SweepTableJson gives, written by the
// project's one CSV writer. `GET /v1/sweeps/{id}/table.csv` and `cablessail run --csv`.
std::string SweepCsv(const jobs::SweepDefinition& definition,
                     const std::vector<jobs::SweepRow>& rows);

}  // namespace cablessail::api
