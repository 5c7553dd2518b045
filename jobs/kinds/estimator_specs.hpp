// The estimator kinds' specs as the engine reads them (nn_fk's data sets, fk_poly's study), shared
// by the kinds and by the tests that regenerate a run's data to check its predictions.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>

#include "engine/fit/sampling.hpp"
#include "engine/fk/fk_poly.hpp"
#include "engine/nn/fk_dataset.hpp"

namespace cablessail::jobs {

// An nn_fk spec's data set of `samples` poses drawn by `distribution` with `seed`.
engine::nn::FkDatasetOptions NnFkDatasetOptions(const nlohmann::json& spec,
                                                engine::Spacing distribution, int samples,
                                                std::uint64_t seed);

// A normalised fk_poly spec as engine::fk::RunFkPoly takes it.
engine::fk::FkPolySpec FkPolySpecFromJson(const nlohmann::json& spec);

}  // namespace cablessail::jobs
