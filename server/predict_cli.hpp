// `cablessail predict RESULT.json INPUTS.csv`: what a saved nn_fk or fk_poly result predicts for
// the rows of a CSV file, in-process (no server), through jobs/kinds/predict.hpp as
// POST /v1/jobs/{id}/predict does. Exit codes as `cablessail run`: 0 done, 2 refused.
#pragma once

#include <string>
#include <vector>

namespace cablessail::server {

int PredictCommand(const std::vector<std::string>& args);

}  // namespace cablessail::server
