// Neural-network forward kinematics (thesis §3.4), the study behind the nn_fk job: a data set of
// statics solves (engine/nn/fk_dataset.hpp) on one tension distribution and a validation set on
// the other, a fully connected ReLU network (engine/nn/mlp.hpp) trained on standardised data
// (training part only) with the half-MSE loss of Eq 3.17, and the SI RMSE per output on both
// validation sets. Seeds: tensions DeriveSeed(seed, 0), the other-distribution validation set
// DeriveSeed(seed, 2), initialisation DeriveSeed(seed, 3), mini-batch order DeriveSeed(seed, 4).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/common/status.hpp"
#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/mlp.hpp"

namespace cablessail::engine::nn {

// A trained regression network with its input/output standardisation.
struct RegressionNetwork {
  Mlp<float> net{std::vector<int>{1, 1}};
  Standardizer input, output;
  std::vector<std::string> input_names, output_names;
  // Per input, the least and greatest value of the training data (SI); empty when unknown (a
  // model stored before they were).
  Eigen::VectorXd input_min, input_max;

  // Raw (SI) inputs, features × samples → raw outputs: standardised (double), the evaluation
  // forward pass (float, engine/nn/infer.hpp), un-standardised (double). The RMSEs a training
  // run reports come from this function.
  Eigen::MatrixXd Predict(const Eigen::MatrixXd& inputs) const;
};

// Weights and biases of a 4 → nodes^layers → 7 network.
long FkParameterCount(int layers, int nodes);

struct FkTrainingSpec {
  FkDatasetOptions dataset;    // the main set: distribution and samples (seeds are set from `seed`)
  int validation_samples = 1;  // held out of the main set, and drawn on the other distribution
  int layers = 1, nodes = 1;
  TrainOptions training;  // epochs, batch_size (capped at the training part), learning_rate,
                          // optimizer, shards; seed and batches_per_progress are set here
  std::uint64_t seed = 0;
};

// Live reports: before each data set (its sample count) and after each epoch.
struct FkTrainingObserver {
  std::function<void(int samples)> on_data_set, on_validation_data_set;
  EpochCallback on_epoch;
};

struct FkRmse {
  std::array<double, 7> per_output{};  // kFkOutputNames order, SI
  double mean = 0.0;
  long samples = 0;
};

// RMSE per pose component (SI) of predicted against true poses (7 × samples each), and their mean.
FkRmse PoseRmse(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth);

struct FkTrainingResult {
  Verdict verdict;  // not converged: too many statics failures, or training diverged
  Spacing distribution = Spacing::kUniformRandom, other = Spacing::kChebyshevRandom;
  FkDataset data, other_data;
  int training = 0, validation = 0, batch_size = 0;
  long parameters = 0;
  TrainOptions options;  // as used
  RegressionNetwork model;
  std::vector<std::string> constant_outputs;  // predicted by their mean (out-of-plane components)
  TrainReport report;
  FkRmse rmse_same, rmse_other;  // held-out split; other distribution's set
  double generation_s = 0.0, training_s = 0.0;
};

// parallel_for runs the statics chains and the mini-batch shards; progress returning false
// throws Cancelled.
FkTrainingResult TrainFkNetwork(const FkTrainingSpec& spec, const ParallelFor& parallel_for,
                                const ProgressCallback& progress,
                                const FkTrainingObserver& observer = {});

}  // namespace cablessail::engine::nn
