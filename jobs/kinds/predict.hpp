// Estimators that estimate: the outputs a stored estimator result predicts for new inputs
// (POST /v1/jobs/{id}/predict, `cablessail predict`).
//   nn_fk    the trained network in result.weights (jobs/kinds/nn_json.hpp), evaluated by
//            engine::nn::RegressionNetwork::Predict — the function the training run's reported
//            validation RMSEs come from, so re-predicting its validation inputs gives them exactly;
//   fk_poly  the chosen polynomial per pose component (result.chosen[].fit), each evaluated by
//            engine::EvaluatePolynomial (Horner), as the fit's R² and RMSEs were.
// Inputs are a table {"columns": [names], "rows": [[numbers], ...]} whose columns are the
// model's inputs in any order; the answer is {"kind", "columns", "rows", "outside_training_range",
// "training_range"}: outputs per row, and per row the input columns whose value lies outside the
// least and greatest value of the training data.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "jobs/core/problem.hpp"

namespace cablessail::jobs {

// Rows one request may ask for (the body limit, 1 MiB by default, allows about 10,000 rows of
// the nn_fk model's four inputs anyway; 10,000 poses of a 3×100 network take ~10 ms on one core).
inline constexpr std::size_t kMaxPredictRows = 10000;

// The kinds whose results predict: nn_fk and fk_poly.
bool IsEstimatorKind(const std::string& kind);
// "nn_fk and fk_poly", for messages.
const char* EstimatorKinds();

// The prediction of `result` (a succeeded job of an estimator kind) for `inputs`, or a 422
// problem whose errors name paths under inputs_path ("/inputs/columns/2", "/inputs/rows/7/1").
// A result that does not hold a loadable model (damaged, or not of this kind) is a 422 naming
// "/result/...".
std::variant<nlohmann::json, Problem> PredictFromResult(const std::string& kind,
                                                        const nlohmann::json& result,
                                                        const nlohmann::json& inputs,
                                                        const std::string& inputs_path = "/inputs");

}  // namespace cablessail::jobs
