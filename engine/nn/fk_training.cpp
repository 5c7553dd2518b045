#include "engine/nn/fk_training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cablessail::engine::nn {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Seconds per statics solve by model, measured on the 2-core dev machine. It only shapes the
// progress bar.
double SolveSeconds(boom::StaticsModel model) {
  switch (model) {
    case boom::StaticsModel::kCc:
      return 1e-5;
    case boom::StaticsModel::kCcsub:
      return 3e-5;
    case boom::StaticsModel::kCosserat:
      return 1e-4;
    default:
      return 1.5e-4;
  }
}

// Progress as a share of the estimated work (statics solves, and ~6 flops per parameter and
// training sample per epoch at ~1.5e10 flop/s), so the fraction moves roughly evenly.
struct ProgressShares {
  double main_data = 0.0, generation = 0.0;
};

ProgressShares Shares(const FkTrainingSpec& spec, double parameters) {
  const int samples = spec.dataset.samples, validation = spec.validation_samples;
  const double solve_s = SolveSeconds(spec.dataset.model);
  const double generation_cost = (samples + validation) * solve_s;
  const double training_cost = static_cast<double>(spec.training.epochs) * (samples - validation) *
                               parameters * 6.0 / 1.5e10;
  ProgressShares s;
  s.generation = generation_cost / (generation_cost + training_cost);
  s.main_data = s.generation * samples / static_cast<double>(samples + validation);
  return s;
}

ProgressCallback Stage(const ProgressCallback& progress, double from, double width) {
  if (!progress) return nullptr;
  return [&progress, from, width](double f) { return progress(from + width * f); };
}

// Standardises with the training part only; out-of-plane components (x2, qx, qz) are zero for
// in-plane bending and are predicted by their mean. Returns the standardised targets.
Eigen::MatrixXd BuildNetwork(const FkTrainingSpec& spec, FkTrainingResult& r) {
  std::vector<int> sizes = {4};
  for (int l = 0; l < spec.layers; ++l) sizes.push_back(spec.nodes);
  sizes.push_back(7);
  auto& model = r.model;
  model = RegressionNetwork{Mlp<float>(sizes), {}, {}, {}, {}, {}, {}};
  model.net.Initialize(DeriveSeed(spec.seed, 3));
  model.input = Standardizer::Fit(r.data.inputs.leftCols(r.training));
  model.output = Standardizer::Fit(r.data.outputs.leftCols(r.training));
  model.input_min = r.data.inputs.leftCols(r.training).rowwise().minCoeff();
  model.input_max = r.data.inputs.leftCols(r.training).rowwise().maxCoeff();
  for (int i = 0; i < 7; ++i) {
    if (model.output.constant[i]) {
      model.net.ClearOutputRow(i);
      r.constant_outputs.emplace_back(kFkOutputNames[i]);
    }
  }
  for (auto name : kFkInputNames) model.input_names.emplace_back(name);
  for (auto name : kFkOutputNames) model.output_names.emplace_back(name);
  Eigen::MatrixXd rs = model.output.Apply(r.data.outputs);
  // Their standardised targets are set to exactly 0 (they are rounding noise, < 1e-9): Adam
  // normalises the step, so even a 1e-10 residual would move the cleared row.
  for (int i = 0; i < 7; ++i) {
    if (model.output.constant[i]) rs.row(i).setZero();
  }
  return rs;
}

void TrainNetwork(const FkTrainingSpec& spec, const Eigen::MatrixXd& rs,
                  const ParallelFor& parallel_for, const ProgressCallback& progress,
                  const EpochCallback& on_epoch, FkTrainingResult& r) {
  const Eigen::MatrixXd xs = r.model.input.Apply(r.data.inputs);
  const Mlp<float>::Matrix x_train = xs.leftCols(r.training).cast<float>();
  const Mlp<float>::Matrix r_train = rs.leftCols(r.training).cast<float>();
  const Mlp<float>::Matrix x_val = xs.rightCols(r.validation).cast<float>();
  const Mlp<float>::Matrix r_val = rs.rightCols(r.validation).cast<float>();
  r.options = spec.training;
  r.options.batch_size = r.batch_size;
  r.options.seed = DeriveSeed(spec.seed, 4);
  // About 1e9 flops (~0.1 s) between two progress calls, so a cancel takes effect well
  // within 1 s.
  r.options.batches_per_progress =
      std::max(1, static_cast<int>(1e9 / (6.0 * r.batch_size * static_cast<double>(r.parameters))));
  const auto t1 = Clock::now();
  r.report = Train(r.model.net, x_train, r_train, &x_val, &r_val, r.options, parallel_for, progress,
                   on_epoch);
  r.training_s = SecondsSince(t1);
}

}  // namespace

Eigen::MatrixXd RegressionNetwork::Predict(const Eigen::MatrixXd& inputs) const {
  // Standardizer::Apply and Invert element by element (a few features per column: plain loops
  // beat Eigen's column-wise broadcasts here), in double, the network in float.
  Mlp<float>::Matrix scaled(inputs.rows(), inputs.cols());
  for (Eigen::Index t = 0; t < inputs.cols(); ++t) {
    for (Eigen::Index i = 0; i < inputs.rows(); ++i)
      scaled(i, t) = static_cast<float>((inputs(i, t) - input.mean(i)) / input.scale(i));
  }
  const Mlp<float>::Matrix y = nn::Predict(net, scaled);
  Eigen::MatrixXd out(y.rows(), y.cols());
  for (Eigen::Index t = 0; t < y.cols(); ++t) {
    for (Eigen::Index i = 0; i < y.rows(); ++i) {
      const double product = static_cast<double>(y(i, t)) * output.scale(i);
      out(i, t) = product + output.mean(i);
    }
  }
  return out;
}

FkRmse PoseRmse(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
  FkRmse out;
  double sum = 0.0;
  const double n = static_cast<double>(truth.cols());
  for (int i = 0; i < 7; ++i) {
    const double rmse =
        n > 0 ? std::sqrt((predicted.row(i) - truth.row(i)).squaredNorm() / n) : 0.0;
    out.per_output[i] = rmse;
    sum += rmse;
  }
  out.mean = sum / 7.0;
  out.samples = truth.cols();
  return out;
}

long FkParameterCount(int layers, int nodes) {
  const long in = 4, out = 7, h = nodes;
  return in * h + h + (layers - 1) * (h * h + h) + h * out + out;
}

FkTrainingResult TrainFkNetwork(const FkTrainingSpec& spec, const ParallelFor& parallel_for,
                                const ProgressCallback& progress,
                                const FkTrainingObserver& observer) {
  FkTrainingResult r;
  const int samples = spec.dataset.samples, validation_requested = spec.validation_samples;
  r.distribution = spec.dataset.distribution;
  r.other = r.distribution == Spacing::kUniformRandom ? Spacing::kChebyshevRandom
                                                      : Spacing::kUniformRandom;
  r.parameters = FkParameterCount(spec.layers, spec.nodes);
  const auto shares = Shares(spec, static_cast<double>(r.parameters));

  const auto t0 = Clock::now();
  if (observer.on_data_set) observer.on_data_set(samples);
  auto main = spec.dataset;
  main.seed = DeriveSeed(spec.seed, 0);
  r.data = GenerateFkDataset(main, parallel_for, Stage(progress, 0.0, shares.main_data));
  if (observer.on_validation_data_set) observer.on_validation_data_set(validation_requested);
  auto other = spec.dataset;
  other.distribution = r.other;
  other.samples = validation_requested;
  other.seed = DeriveSeed(spec.seed, 2);
  r.other_data = GenerateFkDataset(
      other, parallel_for, Stage(progress, shares.main_data, shares.generation - shares.main_data));
  r.generation_s = SecondsSince(t0);

  const int kept = static_cast<int>(r.data.inputs.cols());
  r.validation = std::min(validation_requested, kept - 1);
  r.training = kept - r.validation;
  if (r.training < 1 || r.validation < 1 || kept < samples / 2) {
    r.verdict.message = std::to_string(r.data.unconverged) + " of " + std::to_string(samples) +
                        " statics solves did not converge (first: " + r.data.first_failure + ")";
    return r;
  }
  r.batch_size = std::min(spec.training.batch_size, r.training);
  const Eigen::MatrixXd rs = BuildNetwork(spec, r);
  TrainNetwork(spec, rs, parallel_for, Stage(progress, shares.generation, 1.0 - shares.generation),
               observer.on_epoch, r);
  if (!r.report.finite) {
    r.verdict.message = "training diverged: " + r.report.message;
    return r;
  }
  r.verdict.converged = true;
  r.verdict.iterations = static_cast<int>(r.report.training_loss.size());
  // RMSE in SI units on the held-out split and on the other distribution's set.
  const Eigen::MatrixXd truth_val = r.data.outputs.rightCols(r.validation);
  r.rmse_same = PoseRmse(r.model.Predict(r.data.inputs.rightCols(r.validation)), truth_val);
  r.rmse_other = PoseRmse(r.model.Predict(r.other_data.inputs), r.other_data.outputs);
  return r;
}

}  // namespace cablessail::engine::nn
