// Kind nn_fk (thesis §3.4): neural-network forward kinematics of a boom with two opposing direct
// tendons. Data set from engine/nn/fk_dataset.hpp (a statics solve per tension pair), then a
// fully connected ReLU network (engine/nn/mlp.hpp) trained on standardised data. The job owns its
// threads (jobs/thread_team.hpp) and hands them to the engine as a ParallelFor: statics solves in
// fixed warm-start chains, each mini-batch in `threads` shards summed in shard order.
// Seeds: tensions DeriveSeed(seed, 0), the other-distribution validation set DeriveSeed(seed, 2),
// initialisation DeriveSeed(seed, 3), mini-batch order DeriveSeed(seed, 4).
#include <chrono>
#include <cmath>
#include <sstream>

#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/mlp.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"
#include "jobs/kinds/nn_json.hpp"
#include "jobs/thread_team.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace nn = engine::nn;

// Keeps one mini-batch's work near a tenth of a second so cancellation stays well within 1 s.
constexpr double kMaxBatchParameterProducts = 2e8;

long ParameterCount(int layers, int nodes) {
  const long in = 4, out = 7, h = nodes;
  return in * h + h + (layers - 1) * (h * h + h) + h * out + out;
}

int ValidationCount(const json& spec) {
  const int n = spec["samples"].get<int>();
  return static_cast<int>(std::lround(n * spec["validation_fraction"].get<double>()));
}

engine::Spacing DistributionFromJson(const json& name) {
  engine::Spacing s = engine::Spacing::kUniformRandom;
  engine::ParseSpacing(name.get<std::string>(), s);
  return s;
}

nn::FkDatasetOptions DatasetOptions(const json& spec, engine::Spacing distribution, int samples,
                                    std::uint64_t seed) {
  nn::FkDatasetOptions o;
  o.boom = BoomFromJson(spec["boom"]);
  o.model = ModelFromJson(spec["model"]);
  o.distribution = distribution;
  o.tension_min_n = spec["tension_min_n"];
  o.tension_max_n = spec["tension_max_n"];
  o.samples = samples;
  o.seed = seed;
  o.samples_per_round = 16;
  return o;
}

json RmseJson(const Eigen::MatrixXd& predicted, const Eigen::MatrixXd& truth) {
  json out = json::object();
  double sum = 0.0;
  const double n = static_cast<double>(truth.cols());
  for (int i = 0; i < 7; ++i) {
    const double rmse =
        n > 0 ? std::sqrt((predicted.row(i) - truth.row(i)).squaredNorm() / n) : 0.0;
    out[std::string(nn::kFkOutputNames[i])] = rmse;
    sum += rmse;
  }
  out["mean"] = sum / 7.0;
  out["samples"] = truth.cols();
  return out;
}

class NnFkKind final : public JobKind {
 public:
  NnFkKind()
      : JobKind("nn_fk", "Neural-network forward kinematics from boom statics data (thesis §3.4)",
                3600) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    NormalizeBoomJson(spec["boom"], "/boom", errors);
    if (!spec.contains("learning_rate")) {
      spec["learning_rate"] = spec["optimizer"] == "sgd" ? 1e-4 : 1e-3;
    }
    const int n = spec["samples"].get<int>();
    const int validation = ValidationCount(spec);
    if (validation < 1 || validation > n - 1) {
      std::ostringstream m;
      m << "leaves " << validation << " of " << n
        << " samples for validation; need at least 1 for validation and 1 for training";
      errors.push_back({"/validation_fraction", m.str()});
    } else if (spec["batch_size"].get<int>() > n - validation) {
      errors.push_back({"/batch_size", "must be <= the training samples (" +
                                           std::to_string(n - validation) + ")"});
    }
    const double products = static_cast<double>(spec["batch_size"].get<int>()) *
                            ParameterCount(spec["layers"], spec["nodes"]);
    if (products > kMaxBatchParameterProducts) {
      std::ostringstream m;
      m << "batch_size × network parameters (" << products
        << ") must be <= 2e8 so one mini-batch stays cancellable within a second";
      errors.push_back({"/batch_size", m.str()});
    }
    if (!errors.empty()) return;
    auto o = DatasetOptions(spec, DistributionFromJson(spec["distribution"]), n, 0);
    for (auto e : o.Validate()) {
      if (e.path.rfind("/statics", 0) == 0) continue;  // no statics options in this spec
      errors.push_back(std::move(e));
    }
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    using Clock = std::chrono::steady_clock;
    const std::uint64_t seed = spec["seed"].get<std::uint64_t>();
    const int threads = spec["threads"];
    const int samples = spec["samples"];
    const int validation_requested = ValidationCount(spec);
    const int layers = spec["layers"], nodes = spec["nodes"], epochs = spec["epochs"];
    const auto distribution = DistributionFromJson(spec["distribution"]);
    const auto other = distribution == engine::Spacing::kUniformRandom
                           ? engine::Spacing::kChebyshevRandom
                           : engine::Spacing::kUniformRandom;
    ThreadTeam team(threads);
    const auto parallel_for = team.AsParallelFor();

    // Progress: share of the estimated work (measured on the 2-core dev machine: seconds per
    // statics solve by model; ~6 flops per parameter and training sample per epoch at ~1.5e10
    // flop/s), so the fraction moves roughly evenly. It only shapes the progress bar.
    const std::string model_name = spec["model"];
    const double solve_s = model_name == "cc"         ? 1e-5
                           : model_name == "ccsub"    ? 3e-5
                           : model_name == "cosserat" ? 1e-4
                                                      : 1.5e-4;
    const double parameters = static_cast<double>(ParameterCount(layers, nodes));
    const double generation_cost = (samples + validation_requested) * solve_s;
    const double training_cost =
        static_cast<double>(epochs) * (samples - validation_requested) * parameters * 6.0 / 1.5e10;
    const double generation_share = generation_cost / (generation_cost + training_cost);
    auto stage = [&](double from, double width) {
      return [&context, from, width](double f) { return context.progress(from + width * f); };
    };
    const double main_share =
        generation_share * samples / static_cast<double>(samples + validation_requested);

    const auto t0 = Clock::now();
    context.report("data_set", {{"samples", samples}, {"model", model_name}});
    const auto data =
        nn::GenerateFkDataset(DatasetOptions(spec, distribution, samples, nn::DeriveSeed(seed, 0)),
                              parallel_for, stage(0.0, main_share));
    context.report("validation_data_set", {{"samples", validation_requested}});
    const auto other_data = nn::GenerateFkDataset(
        DatasetOptions(spec, other, validation_requested, nn::DeriveSeed(seed, 2)), parallel_for,
        stage(main_share, generation_share - main_share));
    const double generation_s = std::chrono::duration<double>(Clock::now() - t0).count();

    const int kept = static_cast<int>(data.inputs.cols());
    const int validation = std::min(validation_requested, kept - 1);
    const int training = kept - validation;
    if (training < 1 || validation < 1 || kept < samples / 2) {
      throw JobFailure{"did_not_converge",
                       std::to_string(data.unconverged) + " of " + std::to_string(samples) +
                           " statics solves did not converge (first: " + data.first_failure + ")"};
    }
    const int batch_size = std::min(spec["batch_size"].get<int>(), training);

    // Standardise with the training part only.
    std::vector<int> sizes = {4};
    for (int l = 0; l < layers; ++l) sizes.push_back(nodes);
    sizes.push_back(7);
    NetworkModel model{nn::Mlp<float>(sizes), {}, {}, {}, {}};
    model.net.Initialize(nn::DeriveSeed(seed, 3));
    model.input = nn::Standardizer::Fit(data.inputs.leftCols(training));
    model.output = nn::Standardizer::Fit(data.outputs.leftCols(training));
    // Out-of-plane components (x2, qx, qz) are zero for in-plane bending: predicted by their mean.
    std::vector<std::string> constant_outputs;
    for (int i = 0; i < 7; ++i) {
      if (model.output.constant[i]) {
        model.net.ClearOutputRow(i);
        constant_outputs.emplace_back(nn::kFkOutputNames[i]);
      }
    }
    for (auto name : nn::kFkInputNames) model.input_names.emplace_back(name);
    for (auto name : nn::kFkOutputNames) model.output_names.emplace_back(name);
    const Eigen::MatrixXd xs = model.input.Apply(data.inputs);
    Eigen::MatrixXd rs = model.output.Apply(data.outputs);
    // Their standardised targets are set to exactly 0 (they are rounding noise, < 1e-9): Adam
    // normalises the step, so even a 1e-10 residual would move the cleared row.
    for (int i = 0; i < 7; ++i) {
      if (model.output.constant[i]) rs.row(i).setZero();
    }
    const nn::Mlp<float>::Matrix x_train = xs.leftCols(training).cast<float>();
    const nn::Mlp<float>::Matrix r_train = rs.leftCols(training).cast<float>();
    const nn::Mlp<float>::Matrix x_val = xs.rightCols(validation).cast<float>();
    const nn::Mlp<float>::Matrix r_val = rs.rightCols(validation).cast<float>();

    nn::TrainOptions options;
    options.epochs = epochs;
    options.batch_size = batch_size;
    options.learning_rate = spec["learning_rate"];
    options.optimizer = spec["optimizer"] == "sgd" ? nn::Optimizer::kSgd : nn::Optimizer::kAdam;
    options.seed = nn::DeriveSeed(seed, 4);
    options.shards = threads;
    // About 1e9 flops (~0.1 s) between two progress calls, so a cancel takes effect well
    // within 1 s (one mini-batch is bounded by kMaxBatchParameterProducts).
    options.batches_per_progress =
        std::max(1, static_cast<int>(1e9 / (6.0 * batch_size * parameters)));
    const auto t1 = Clock::now();
    // Live numbers per epoch: the standardised half-MSE losses of Eq 3.17 (dimensionless).
    const auto on_epoch = [&context, epochs](const nn::TrainReport& r) {
      context.report(
          "training",
          {{"epoch", r.training_loss.size()},
           {"epochs", epochs},
           {"training_loss",
            r.training_loss.empty() ? json(nullptr) : json(r.training_loss.back())},
           {"validation_loss",
            r.validation_loss.empty() ? json(nullptr) : json(r.validation_loss.back())}});
    };
    const auto report =
        nn::Train(model.net, x_train, r_train, &x_val, &r_val, options, parallel_for,
                  stage(generation_share, 1.0 - generation_share), on_epoch);
    const double training_s = std::chrono::duration<double>(Clock::now() - t1).count();
    if (!report.finite)
      throw JobFailure{"did_not_converge", "training diverged: " + report.message};

    // RMSE in SI units on the held-out split and on the other distribution's set.
    const Eigen::MatrixXd truth_val = data.outputs.rightCols(validation);
    const json rmse_same = RmseJson(model.Predict(data.inputs.rightCols(validation)), truth_val);
    const json rmse_other = RmseJson(model.Predict(other_data.inputs), other_data.outputs);
    const std::string same_name(engine::SpacingName(distribution));
    const std::string other_name(engine::SpacingName(other));

    json rows = json::array();
    for (std::size_t e = 0; e < report.training_loss.size(); ++e) {
      rows.push_back({static_cast<int>(e + 1), report.training_loss[e], report.validation_loss[e]});
    }
    json inputs = json::array(), outputs = json::array();
    for (auto name : nn::kFkInputNames) inputs.push_back(std::string(name));
    for (auto name : nn::kFkOutputNames) outputs.push_back(std::string(name));

    std::ostringstream summary;
    summary << layers << "×" << nodes << " ReLU net, " << spec["optimizer"].get<std::string>()
            << ", " << epochs << " epochs on " << training << " " << same_name << " samples ("
            << spec["model"].get<std::string>() << "): loss " << report.training_loss.front()
            << " → " << report.training_loss.back() << ", validation "
            << report.validation_loss.back() << "; x1 RMSE " << rmse_same["x1_m"].get<double>()
            << " m (" << same_name << "), " << rmse_other["x1_m"].get<double>() << " m ("
            << other_name << ")";
    if (data.unconverged + other_data.unconverged > 0) {
      summary << "; " << data.unconverged + other_data.unconverged
              << " unconverged samples dropped";
    }
    return {{"training_curve",
             {{"columns", {"epoch", "training_loss", "validation_loss"}}, {"rows", rows}}},
            {"validation_loss", report.validation_loss.back()},
            {"validation_rmse", {{same_name, rmse_same}, {other_name, rmse_other}}},
            {"average_pose_rmse", rmse_same["mean"]},
            {"weights", NetworkToJson(model)},
            {"dataset",
             {{"distribution", same_name},
              {"samples_requested", samples},
              {"training", training},
              {"validation", validation},
              {"unconverged", data.unconverged},
              {"first_failure", data.unconverged ? json(data.first_failure) : json(nullptr)},
              {"max_newton_iterations", std::max(data.max_iterations, other_data.max_iterations)},
              {"inputs", inputs},
              {"outputs", outputs},
              {"other_validation",
               {{"distribution", other_name},
                {"samples_requested", validation_requested},
                {"samples", other_data.inputs.cols()},
                {"unconverged", other_data.unconverged},
                {"first_failure",
                 other_data.unconverged ? json(other_data.first_failure) : json(nullptr)}}}}},
            {"training",
             {{"optimizer", spec["optimizer"]},
              {"learning_rate", options.learning_rate},
              {"batch_size", batch_size},
              {"epochs", epochs},
              {"shards", threads},
              {"parameters", static_cast<long>(parameters)},
              {"constant_outputs", constant_outputs},
              {"loss",
               "half mean squared error, 1/(2B)·Σ‖r − y‖² over standardised outputs (Eq 3.17)"}}},
            {"timing", {{"data_generation_s", generation_s}, {"training_s", training_s}}},
            {"summary", summary.str()}};
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeNnFkKind() { return std::make_unique<NnFkKind>(); }

}  // namespace cablessail::jobs
