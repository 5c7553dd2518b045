// Kind nn_fk (thesis §3.4): neural-network forward kinematics of a boom with two opposing direct
// tendons. JSON <-> engine::nn::FkTrainingSpec; data sets, training and RMSE are
// engine/nn/fk_training.hpp (TrainFkNetwork). The job owns its threads (jobs/core/thread_team.hpp)
// and hands them to the engine as a ParallelFor: statics solves in fixed warm-start chains, each
// mini-batch in `threads` shards summed in shard order.
#include <chrono>
#include <cmath>
#include <sstream>

#include "engine/nn/fk_training.hpp"
#include "jobs/core/thread_team.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/estimator_specs.hpp"
#include "jobs/kinds/kinds.hpp"
#include "jobs/kinds/nn_json.hpp"

namespace cablessail::jobs {

namespace nn = engine::nn;

nn::FkDatasetOptions NnFkDatasetOptions(const json& spec, engine::Spacing distribution, int samples,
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

namespace {

using engine::FieldErrors;

// Keeps one mini-batch's work near a tenth of a second so cancellation stays well within 1 s.
constexpr double kMaxBatchParameterProducts = 2e8;

int ValidationCount(const json& spec) {
  const int n = spec["samples"].get<int>();
  return static_cast<int>(std::lround(n * spec["validation_fraction"].get<double>()));
}

engine::Spacing DistributionFromJson(const json& name) {
  engine::Spacing s = engine::Spacing::kUniformRandom;
  engine::ParseSpacing(name.get<std::string>(), s);
  return s;
}

json RmseJson(const nn::FkRmse& r) {
  json out = json::object();
  for (int i = 0; i < 7; ++i) out[std::string(nn::kFkOutputNames[i])] = r.per_output[i];
  out["mean"] = r.mean;
  out["samples"] = r.samples;
  return out;
}

// The training curve as a {columns, rows} table: every epoch, or at most max_rows of them evenly
// spaced (the first and the latest always kept) for the live view a dashboard polls.
json CurveTable(const nn::TrainReport& report, std::size_t max_rows) {
  const std::size_t n = report.training_loss.size();
  const std::size_t stride =
      max_rows == 0 || n <= max_rows ? 1 : (n + max_rows - 2) / (max_rows - 1);
  json rows = json::array();
  const auto row = [&](std::size_t e) {
    const json validation =
        e < report.validation_loss.size() ? json(report.validation_loss[e]) : json(nullptr);
    rows.push_back({static_cast<int>(e + 1), report.training_loss[e], validation});
  };
  for (std::size_t e = 0; e < n; e += stride) row(e);
  if (n > 0 && (n - 1) % stride != 0) row(n - 1);
  return {{"columns", {"epoch", "training_loss", "validation_loss"}}, {"rows", rows}};
}

// Rows of the live training curve (a few KB per report, written at most kLiveReportSeconds apart).
constexpr std::size_t kLiveCurveRows = 200;
constexpr double kLiveReportSeconds = 0.25;

nn::FkTrainingSpec TrainingFromJson(const json& spec) {
  nn::FkTrainingSpec t;
  t.dataset =
      NnFkDatasetOptions(spec, DistributionFromJson(spec["distribution"]), spec["samples"], 0);
  t.validation_samples = ValidationCount(spec);
  t.layers = spec["layers"];
  t.nodes = spec["nodes"];
  t.training.epochs = spec["epochs"];
  t.training.batch_size = spec["batch_size"];
  t.training.learning_rate = spec["learning_rate"];
  t.training.optimizer = spec["optimizer"] == "sgd" ? nn::Optimizer::kSgd : nn::Optimizer::kAdam;
  t.training.shards = spec["threads"];
  t.seed = spec["seed"].get<std::uint64_t>();
  return t;
}

json ResultJson(const json& spec, const nn::FkTrainingResult& t);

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
                            nn::FkParameterCount(spec["layers"], spec["nodes"]);
    if (products > kMaxBatchParameterProducts) {
      std::ostringstream m;
      m << "batch_size × network parameters (" << products
        << ") must be <= 2e8 so one mini-batch stays cancellable within a second";
      errors.push_back({"/batch_size", m.str()});
    }
    if (!errors.empty()) return;
    auto o = NnFkDatasetOptions(spec, DistributionFromJson(spec["distribution"]), n, 0);
    for (auto e : o.Validate()) {
      if (e.path.rfind("/statics", 0) == 0) continue;  // no statics options in this spec
      errors.push_back(std::move(e));
    }
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    const std::string model_name = spec["model"];
    ThreadTeam team(spec["threads"].get<int>());
    nn::FkTrainingObserver observer;
    observer.on_data_set = [&](int samples) {
      context.report("data_set", {{"samples", samples}, {"model", model_name}});
    };
    observer.on_validation_data_set = [&](int samples) {
      context.report("validation_data_set", {{"samples", samples}});
    };
    // Live numbers: the latest epoch's standardised half-MSE losses of Eq 3.17 (dimensionless)
    // and the curve so far, at most every kLiveReportSeconds and at the last epoch.
    const int epochs = spec["epochs"];
    auto last_report = std::chrono::steady_clock::time_point{};
    observer.on_epoch = [&context, epochs, &last_report](const nn::TrainReport& r) {
      const auto now = std::chrono::steady_clock::now();
      const int epoch = static_cast<int>(r.training_loss.size());
      if (epoch < epochs &&
          std::chrono::duration<double>(now - last_report).count() < kLiveReportSeconds)
        return;
      last_report = now;
      context.report("training",
                     {{"epoch", epoch},
                      {"epochs", epochs},
                      {"training_loss",
                       r.training_loss.empty() ? json(nullptr) : json(r.training_loss.back())},
                      {"validation_loss",
                       r.validation_loss.empty() ? json(nullptr) : json(r.validation_loss.back())},
                      {"curve", CurveTable(r, kLiveCurveRows)}});
    };
    const auto t = nn::TrainFkNetwork(TrainingFromJson(spec), team.AsParallelFor(),
                                      context.progress, observer);
    if (!t.verdict.converged) throw JobFailure{"did_not_converge", t.verdict.message};
    return ResultJson(spec, t);
  }
};

json ResultJson(const json& spec, const nn::FkTrainingResult& t) {
  const auto& report = t.report;
  const auto& data = t.data;
  const auto& other_data = t.other_data;
  const int layers = spec["layers"], nodes = spec["nodes"], epochs = spec["epochs"];
  const int samples = spec["samples"];
  const int training = t.training, validation = t.validation;
  const json rmse_same = RmseJson(t.rmse_same);
  const json rmse_other = RmseJson(t.rmse_other);
  const std::string same_name(engine::SpacingName(t.distribution));
  const std::string other_name(engine::SpacingName(t.other));
  json inputs = json::array(), outputs = json::array();
  for (auto name : nn::kFkInputNames) inputs.push_back(std::string(name));
  for (auto name : nn::kFkOutputNames) outputs.push_back(std::string(name));

  std::ostringstream summary;
  summary << layers << "×" << nodes << " ReLU net, " << spec["optimizer"].get<std::string>() << ", "
          << epochs << " epochs on " << training << " " << same_name << " samples ("
          << spec["model"].get<std::string>() << "): loss " << report.training_loss.front() << " → "
          << report.training_loss.back() << ", validation " << report.validation_loss.back()
          << "; x1 RMSE " << rmse_same["x1_m"].get<double>() << " m (" << same_name << "), "
          << rmse_other["x1_m"].get<double>() << " m (" << other_name << ")";
  if (data.unconverged + other_data.unconverged > 0) {
    summary << "; " << data.unconverged + other_data.unconverged << " unconverged samples dropped";
  }
  return {
      {"training_curve", CurveTable(report, 0)},
      {"validation_loss", report.validation_loss.back()},
      {"validation_rmse", {{same_name, rmse_same}, {other_name, rmse_other}}},
      {"average_pose_rmse", rmse_same["mean"]},
      {"weights", NetworkToJson(t.model)},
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
          {"samples_requested", ValidationCount(spec)},
          {"samples", other_data.inputs.cols()},
          {"unconverged", other_data.unconverged},
          {"first_failure",
           other_data.unconverged ? json(other_data.first_failure) : json(nullptr)}}}}},
      {"training",
       {{"optimizer", spec["optimizer"]},
        {"learning_rate", t.options.learning_rate},
        {"batch_size", t.batch_size},
        {"epochs", epochs},
        {"shards", t.options.shards},
        {"parameters", t.parameters},
        {"constant_outputs", t.constant_outputs},
        {"loss", "half mean squared error, 1/(2B)·Σ‖r − y‖² over standardised outputs (Eq 3.17)"}}},
      {"timing", {{"data_generation_s", t.generation_s}, {"training_s", t.training_s}}},
      {"summary", summary.str()}};
}

}  // namespace

std::unique_ptr<JobKind> MakeNnFkKind() { return std::make_unique<NnFkKind>(); }

}  // namespace cablessail::jobs
