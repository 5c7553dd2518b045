// Training data for the neural-network forward kinematics (thesis §3.4): a boom with two direct
// tendons on one bending axis, at hole angles 0° and 180°, each with a random tension on
// [tension_min_n, tension_max_n] (uniform-random or Chebyshev-random, engine/fit/sampling.hpp,
// Eq 3.3). For each tension pair the statics model (engine/boom/statics.hpp) gives
//   inputs  (4): tension_0_n, tension_180_n, cable_displacement_0_m, cable_displacement_180_m
//                (the cable displacement is the tendon's base-to-tip path shortening);
//   outputs (7): the tip pose [x1_m, x2_m, x3_m, qw, qx, qy, qz] (base frame, SI).
// The bending is set mostly by the tension difference, so samples are solved in order of
// T_0 − T_180 in a fixed number of warm-started chains (independent of the thread count, so the
// data are the same for every thread count). A sample whose solve does not converge is dropped and
// counted; nothing is made up for it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/boom/statics.hpp"
#include "engine/common/status.hpp"
#include "engine/fit/sampling.hpp"
#include "engine/nn/mlp.hpp"

namespace cablessail::engine::nn {

inline constexpr std::array<std::string_view, 4> kFkInputNames = {
    "tension_0_n", "tension_180_n", "cable_displacement_0_m", "cable_displacement_180_m"};
inline constexpr std::array<std::string_view, 7> kFkOutputNames = {"x1_m", "x2_m", "x3_m", "qw",
                                                                   "qx",   "qy",   "qz"};

struct FkDatasetOptions {
  boom::BoomSpec boom;
  boom::StaticsModel model = boom::StaticsModel::kCcsub;
  boom::StaticsOptions statics;
  Spacing distribution = Spacing::kUniformRandom;  // kUniformRandom or kChebyshevRandom
  double tension_min_n = 0.0, tension_max_n = 85.0;
  int samples = 0;
  std::uint64_t seed = 0;
  int chains = 8;              // warm-start chains (fixed: the data do not depend on threads)
  int samples_per_round = 64;  // per chain between two progress calls

  FieldErrors Validate() const;  // paths "/samples", "/tension_max_n", "/boom/...", ...
};

struct FkDataset {
  Eigen::MatrixXd inputs;     // 4 × n, columns in draw order (dropped samples removed)
  Eigen::MatrixXd outputs;    // 7 × n
  int requested = 0;          // samples drawn
  int unconverged = 0;        // dropped because the statics did not converge
  std::string first_failure;  // tensions and verdict of the first dropped sample
  int max_iterations = 0;     // most Newton iterations any kept sample needed
};

FkDataset GenerateFkDataset(const FkDatasetOptions& options,
                            const ParallelFor& parallel_for = SequentialFor,
                            const ProgressCallback& progress = nullptr);

}  // namespace cablessail::engine::nn
