// JSON form of a trained regression network with its input/output standardisation
// ("cablessail.mlp/1", schemas/nn_fk.result.json#/properties/weights), so a later job can load
// the weights an nn_fk job produced and predict with them.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/nn/fk_training.hpp"

namespace cablessail::jobs {

using NetworkModel = engine::nn::RegressionNetwork;

nlohmann::json NetworkToJson(const NetworkModel& model);
// Checks shapes and finiteness; errors name paths relative to the weights object ("/layers/2").
std::optional<NetworkModel> NetworkFromJson(const nlohmann::json& weights,
                                            engine::FieldErrors& errors);

}  // namespace cablessail::jobs
