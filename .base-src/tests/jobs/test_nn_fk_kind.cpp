// Kind nn_fk end to end: validation as 422 problems with field paths, a small run against the
// result schema, reproducibility for a fixed seed, loading the weights to predict, cancellation.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"
#include "jobs/core/thread_team.hpp"
#include "jobs/kinds/nn_json.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;

const JobKind& NnFk() { return *BuiltinKinds().Find("nn_fk"); }

json SmallSpec() {
  return json::parse(R"({"boom": {"preset": "solar_cruiser"}, "model": "ccsub", "samples": 600,
                         "layers": 2, "nodes": 16, "epochs": 8, "batch_size": 32,
                         "optimizer": "adam", "seed": 3})");
}

std::map<std::string, std::string> ErrorsOf(const json& spec) {
  auto parsed = ParseJobRequest(json{{"kind", "nn_fk"}, {"spec", spec}}, BuiltinKinds());
  std::map<std::string, std::string> out;
  if (auto* p = std::get_if<Problem>(&parsed)) {
    EXPECT_EQ(StoredStatus(p->code), 422);
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}

json RunNnFk(const json& spec) {
  FieldErrors errors;
  auto normalized = NnFk().Normalize(spec, errors);
  EXPECT_TRUE(normalized) << (errors.empty() ? "" : errors[0].path + " " + errors[0].message);
  const auto outcome = NnFk().Run(*normalized, RunContext{});
  EXPECT_TRUE(outcome.result) << outcome.error.detail;
  return outcome.result ? *outcome.result : json();
}

TEST(NnFkKind, NormalizesDefaults) {
  auto parsed = ParseJobRequest(json{{"kind", "nn_fk"}, {"spec", SmallSpec()}}, BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed));
  const auto& spec = std::get<JobRequest>(parsed).spec;
  EXPECT_EQ(spec["validation_fraction"], 0.1);
  EXPECT_EQ(spec["distribution"], "uniform_random");
  EXPECT_EQ(spec["learning_rate"], 1e-3);  // adam's default
  EXPECT_EQ(spec["threads"], 2);
  EXPECT_EQ(spec["tension_max_n"], 85);
  EXPECT_TRUE(spec["boom"].contains("length_m"));  // preset expanded
  auto sgd = SmallSpec();
  sgd["optimizer"] = "sgd";
  auto parsed_sgd = ParseJobRequest(json{{"kind", "nn_fk"}, {"spec", sgd}}, BuiltinKinds());
  EXPECT_EQ(std::get<JobRequest>(parsed_sgd).spec["learning_rate"], 1e-4);  // the thesis' rate
}

TEST(NnFkKind, RejectsBadSpecsNamingTheField) {
  auto s = SmallSpec();
  s["layers"] = 0;
  s["samples"] = 1;
  s["validation_fraction"] = 1;
  s["optimizer"] = "rmsprop";
  auto e = ErrorsOf(s);
  EXPECT_EQ(e.count("/spec/layers"), 1u);
  EXPECT_EQ(e.count("/spec/samples"), 1u);
  EXPECT_EQ(e.count("/spec/validation_fraction"), 1u);
  EXPECT_EQ(e.count("/spec/optimizer"), 1u);

  s = SmallSpec();
  s["samples"] = 5;
  s["validation_fraction"] = 0.05;  // rounds to 0 validation samples
  e = ErrorsOf(s);
  EXPECT_NE(e["/spec/validation_fraction"].find("leaves 0 of 5"), std::string::npos);

  s = SmallSpec();
  s["batch_size"] = 1000;  // more than the 540 training samples
  e = ErrorsOf(s);
  EXPECT_EQ(e["/spec/batch_size"], "must be <= the training samples (540)");

  s = SmallSpec();
  s["tension_min_n"] = 90;
  e = ErrorsOf(s);
  EXPECT_EQ(e["/spec/tension_max_n"], "must be a finite number > tension_min_n");

  s = SmallSpec();
  s["boom"]["length_m"] = -1;
  s["colour"] = "red";
  s.erase("seed");
  e = ErrorsOf(s);
  EXPECT_EQ(e.count("/spec/boom/length_m"), 1u);
  EXPECT_EQ(e.count("/spec/colour"), 1u);
  EXPECT_EQ(e.count("/spec/seed"), 1u);

  s = SmallSpec();
  s["layers"] = 10;
  s["nodes"] = 512;
  s["batch_size"] = 128;
  e = ErrorsOf(s);
  EXPECT_NE(e["/spec/batch_size"].find("cancellable"), std::string::npos);
}

TEST(NnFkKind, RunsLearnsAndMatchesTheResultSchema) {
  const json r = RunNnFk(SmallSpec());
  ASSERT_TRUE(r.is_object());
  FieldErrors errors;
  NnFk().result_schema().Validate(r, errors);
  EXPECT_TRUE(errors.empty()) << errors[0].path << " " << errors[0].message;
  const auto& rows = r["training_curve"]["rows"];
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_LT(rows.back()[1].get<double>(), 0.5 * rows.front()[1].get<double>());
  EXPECT_LT(rows.back()[2].get<double>(), rows.front()[2].get<double>());
  EXPECT_EQ(r["dataset"]["training"], 540);
  EXPECT_EQ(r["dataset"]["validation"], 60);
  EXPECT_EQ(r["dataset"]["unconverged"], 0);
  EXPECT_EQ(r["dataset"]["other_validation"]["samples"], 60);
  EXPECT_EQ(r["validation_rmse"]["uniform_random"]["samples"], 60);
  EXPECT_EQ(r["validation_rmse"]["chebyshev_random"]["samples"], 60);
  // In-plane bending: x2, qx, qz are zero and predicted by their mean.
  EXPECT_EQ(r["training"]["constant_outputs"], json::parse(R"(["x2_m", "qx", "qz"])"));
  EXPECT_LT(r["validation_rmse"]["uniform_random"]["x2_m"].get<double>(), 1e-9);
  EXPECT_GT(r["validation_rmse"]["uniform_random"]["x1_m"].get<double>(), 0.0);
  EXPECT_EQ(r["weights"]["layer_sizes"], json::parse("[4, 16, 16, 7]"));
  EXPECT_TRUE(r["timing"]["training_s"].is_number());
  EXPECT_FALSE(r["summary"].get<std::string>().empty());
}

TEST(NnFkKind, SameSeedSameWeightsAndTheWeightsPredict) {
  auto spec = SmallSpec();
  spec["epochs"] = 3;
  const json a = RunNnFk(spec);
  const json b = RunNnFk(spec);
  EXPECT_EQ(a["weights"], b["weights"]);
  EXPECT_EQ(a["training_curve"], b["training_curve"]);
  spec["seed"] = 4;
  const json c = RunNnFk(spec);
  EXPECT_NE(a["weights"], c["weights"]);

  // A later job loads the weights and predicts the pose of a new tension pair.
  const json trained = RunNnFk(SmallSpec());
  FieldErrors errors;
  const auto model = NetworkFromJson(trained["weights"], errors);
  ASSERT_TRUE(model) << errors[0].path << " " << errors[0].message;
  EXPECT_EQ(NetworkToJson(*model), trained["weights"]);
  const auto& boom_spec = engine::boom::FindBoomPreset("solar_cruiser")->spec;
  engine::boom::StaticsLoad load;
  load.tendons = {
      {engine::boom::TendonRouting::kDirect, 0.0, 0.0, engine::boom::Handedness::kRight, 60.0},
      {engine::boom::TendonRouting::kDirect, 180.0, 0.0, engine::boom::Handedness::kRight, 20.0}};
  const auto truth =
      engine::boom::SolveStatics(boom_spec, load, engine::boom::StaticsModel::kCcsub);
  ASSERT_TRUE(truth.verdict.converged);
  Eigen::MatrixXd x(4, 1);
  x << 60.0, 20.0, truth.tendon_displacement_m[0], truth.tendon_displacement_m[1];
  const Eigen::MatrixXd y = model->Predict(x);
  // One interior point: within a few validation RMSEs of the statics (not a tuned bound).
  const double rmse_x1 = trained["validation_rmse"]["uniform_random"]["x1_m"];
  EXPECT_NEAR(y(0, 0), truth.tip.position_m.x(), 4.0 * rmse_x1);
  const double rmse_x3 = trained["validation_rmse"]["uniform_random"]["x3_m"];
  EXPECT_NEAR(y(2, 0), truth.tip.position_m.z(), 4.0 * rmse_x3);
  EXPECT_EQ(y(1, 0), trained["weights"]["output_scaling"]["mean"][1].get<double>());

  auto broken = a["weights"];
  broken["layers"][1]["biases"].push_back(1.0);
  errors.clear();
  EXPECT_FALSE(NetworkFromJson(broken, errors));
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].path, "/layers/1");
}

// The live report a dashboard polls carries the training curve so far, thinned to at most 200
// epochs; the last report (the final epoch) ends on the same row as the result's curve.
TEST(NnFkKind, LiveReportsCarryTheCurveSoFarAndEndOnTheResultsLastEpoch) {
  auto spec = SmallSpec();
  spec["samples"] = 200;
  spec["layers"] = 1;
  spec["nodes"] = 4;
  spec["epochs"] = 450;
  FieldErrors errors;
  const auto normalized = NnFk().Normalize(spec, errors);
  ASSERT_TRUE(normalized);
  std::vector<json> reports;
  RunContext context;
  context.report = [&](const std::string& phase, const json& live) {
    if (phase == "training") reports.push_back(live);
  };
  const auto outcome = NnFk().Run(*normalized, context);
  ASSERT_TRUE(outcome.result) << outcome.error.detail;
  ASSERT_FALSE(reports.empty());
  // Throttled: far fewer reports than epochs, but always the last one.
  EXPECT_LT(reports.size(), 450u);
  const json& last = reports.back();
  EXPECT_EQ(last["epoch"], 450);
  const auto& rows = last["curve"]["rows"];
  ASSERT_LE(rows.size(), 200u);
  ASSERT_GE(rows.size(), 150u);
  EXPECT_EQ(rows.front()[0], 1);
  EXPECT_EQ(rows.back()[0], 450);
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_LT(rows[i - 1][0], rows[i][0]);
  const auto& full = (*outcome.result)["training_curve"]["rows"];
  ASSERT_EQ(full.size(), 450u);
  EXPECT_EQ(rows.back(), full.back());
  EXPECT_EQ(rows[1], full[rows[1][0].get<int>() - 1]);
  EXPECT_EQ(last["training_loss"], full.back()[1]);
}

TEST(NnFkKind, CancelsDuringDataGenerationAndTraining) {
  for (double stop_at : {0.05, 0.6}) {
    auto spec = SmallSpec();
    spec["samples"] = 4000;
    spec["epochs"] = 30;
    FieldErrors errors;
    auto normalized = NnFk().Normalize(spec, errors);
    ASSERT_TRUE(normalized);
    RunContext context;
    double last = 0.0;
    context.progress = [&](double f) {
      EXPECT_GE(f, last - 1e-12);
      last = f;
      return f < stop_at;
    };
    const auto outcome = NnFk().Run(*normalized, context);
    EXPECT_FALSE(outcome.result);
    EXPECT_TRUE(outcome.cancelled);
    EXPECT_GE(last, stop_at);
    EXPECT_LT(last, stop_at + 0.1);
  }
}

TEST(ThreadTeam, RunsEveryIndexOnceAndRethrows) {
  ThreadTeam team(3);
  std::vector<std::atomic<int>> hits(100);
  for (int round = 0; round < 50; ++round) {
    team.For(100, [&](int i) { hits[i].fetch_add(1); });
  }
  for (auto& h : hits) EXPECT_EQ(h.load(), 50);
  EXPECT_THROW(team.For(10,
                        [](int i) {
                          if (i == 7) throw std::runtime_error("seven");
                        }),
               std::runtime_error);
  int after = 0;
  team.For(1, [&](int) { ++after; });
  EXPECT_EQ(after, 1);
}

}  // namespace
}  // namespace cablessail::jobs
