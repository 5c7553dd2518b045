// Predictions from stored estimator results (jobs/kinds/predict.hpp): an nn_fk result re-predicts
// its own validation sets to the reported RMSEs bit for bit, an fk_poly result its validation
// solves to the reported RMSEs; the training-range flags; and each refusal as a 422 naming the
// field (wrong, missing, repeated columns, ragged rows, non-numeric cells, too many rows, a kind
// that does not predict, a result without a model).
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "engine/fk/fk_poly.hpp"
#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/fk_training.hpp"
#include "jobs/core/kind.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/estimator_specs.hpp"
#include "jobs/kinds/predict.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace nn = engine::nn;

json RunKind(const std::string& kind, const json& spec, json* normalized_out = nullptr) {
  FieldErrors errors;
  const JobKind& k = *BuiltinKinds().Find(kind);
  auto normalized = k.Normalize(spec, errors);
  EXPECT_TRUE(normalized) << (errors.empty() ? "" : errors[0].path + " " + errors[0].message);
  if (normalized_out) *normalized_out = *normalized;
  const auto outcome = k.Run(*normalized, RunContext{});
  EXPECT_TRUE(outcome.result) << outcome.error.detail;
  return outcome.result ? *outcome.result : json();
}

json Table(const std::vector<std::string>& columns, const Eigen::MatrixXd& inputs) {
  json rows = json::array();
  for (Eigen::Index t = 0; t < inputs.cols(); ++t)
    rows.push_back(std::vector<double>(inputs.col(t).data(), inputs.col(t).data() + inputs.rows()));
  return {{"columns", columns}, {"rows", rows}};
}

json Predicted(const std::string& kind, const json& result, const json& inputs) {
  auto answer = PredictFromResult(kind, result, inputs);
  if (auto* p = std::get_if<Problem>(&answer)) {
    ADD_FAILURE() << p->detail
                  << (p->errors.empty() ? ""
                                        : ": " + p->errors[0].path + " " + p->errors[0].message);
    return json();
  }
  return std::get<json>(answer);
}

std::map<std::string, std::string> Refused(const std::string& kind, const json& result,
                                           const json& inputs) {
  auto answer = PredictFromResult(kind, result, inputs);
  std::map<std::string, std::string> out;
  const auto* p = std::get_if<Problem>(&answer);
  EXPECT_TRUE(p) << "expected a problem";
  if (!p) return out;
  EXPECT_EQ(StoredStatus(p->code), 422);
  for (const auto& e : p->errors) out[e.path] = e.message;
  return out;
}

const char* kNnSpec = R"({"boom": {"preset": "solar_cruiser"}, "model": "cc", "samples": 400,
    "layers": 2, "nodes": 16, "epochs": 6, "batch_size": 32, "optimizer": "adam", "seed": 5})";

// The data sets the nn_fk kind trained and validated on, generated again from the spec (the
// seeds of engine/nn/fk_training.hpp; the data do not depend on the threads).
nn::FkDataset DataSet(const json& spec, engine::Spacing distribution, int samples,
                      std::uint64_t stream) {
  return nn::GenerateFkDataset(NnFkDatasetOptions(
      spec, distribution, samples, nn::DeriveSeed(spec["seed"].get<std::uint64_t>(), stream)));
}

Eigen::MatrixXd Outputs(const json& answer) {
  Eigen::MatrixXd y(answer["columns"].size(), answer["rows"].size());
  for (std::size_t t = 0; t < answer["rows"].size(); ++t)
    for (std::size_t i = 0; i < answer["columns"].size(); ++i)
      y(i, t) = answer["rows"][t][i].get<double>();
  return y;
}

TEST(Predict, NnFkResultRepredictsItsValidationSetsToTheReportedRmseBitForBit) {
  json spec;
  const json result = RunKind("nn_fk", json::parse(kNnSpec), &spec);
  const int samples = spec["samples"], validation = result["dataset"]["validation"];
  const auto main = DataSet(spec, engine::Spacing::kUniformRandom, samples, 0);
  const int other_samples = result["dataset"]["other_validation"]["samples_requested"];
  const auto other = DataSet(spec, engine::Spacing::kChebyshevRandom, other_samples, 2);
  const json columns = result["weights"]["inputs"];
  const std::vector<std::string> names = columns.get<std::vector<std::string>>();
  struct Set {
    const char* name;
    Eigen::MatrixXd x, truth;
  };
  for (const auto& set : {Set{"uniform_random", main.inputs.rightCols(validation),
                              main.outputs.rightCols(validation)},
                          Set{"chebyshev_random", other.inputs, other.outputs}}) {
    // columns in another order than the model's: the answer does not depend on it
    std::vector<std::string> shuffled = {names[2], names[0], names[3], names[1]};
    Eigen::MatrixXd x(4, set.x.cols());
    x << set.x.row(2), set.x.row(0), set.x.row(3), set.x.row(1);
    const json answer = Predicted("nn_fk", result, Table(shuffled, x));
    ASSERT_EQ(answer["columns"], result["weights"]["outputs"]);
    const auto rmse = nn::PoseRmse(Outputs(answer), set.truth);
    const json& reported = result["validation_rmse"][set.name];
    for (int i = 0; i < 7; ++i) {
      const std::string output(nn::kFkOutputNames[i]);
      EXPECT_EQ(rmse.per_output[i], reported[output].get<double>()) << set.name << " " << output;
    }
    EXPECT_EQ(rmse.mean, reported["mean"].get<double>()) << set.name;
  }
}

TEST(Predict, NnFkFlagsTheColumnsOutsideTheTrainingRange) {
  const json result = RunKind("nn_fk", json::parse(kNnSpec));
  const json& range = result["weights"]["training_range"];
  ASSERT_TRUE(range.is_object());
  const double t0_max = range["max"][0], d1_min = range["min"][3];
  const json inputs = {
      {"columns", result["weights"]["inputs"]},
      {"rows", {{40.0, 40.0, 0.0, 0.0}, {t0_max + 1.0, 40.0, 0.0, d1_min - 0.01}}}};
  const json answer = Predicted("nn_fk", result, inputs);
  EXPECT_EQ(answer["outside_training_range"][0], json::array());
  EXPECT_EQ(answer["outside_training_range"][1], json({"tension_0_n", "cable_displacement_180_m"}));
  EXPECT_EQ(answer["training_range"]["min"], range["min"]);
  EXPECT_EQ(answer["rows"].size(), 2u);
  // a model stored without the range: predicted, the flags unknown (null)
  json old = result;
  old["weights"].erase("training_range");
  const json unknown = Predicted("nn_fk", old, inputs);
  EXPECT_EQ(unknown["rows"], answer["rows"]);
  EXPECT_TRUE(unknown["outside_training_range"][1].is_null());
  EXPECT_TRUE(unknown["training_range"].is_null());
}

TEST(Predict, FkPolyResultRepredictsItsValidationSolvesToTheReportedRmse) {
  json spec;
  const json result = RunKind("fk_poly", json::parse(R"({"boom": {"preset": "solar_cruiser"},
      "model": "cc", "tension_n": {"points": 41}, "orders": [1, 2, 3, 4, 5, 6],
      "validation_points": 60})"),
                              &spec);
  // the same study in the engine, for its validation solves
  const engine::fk::FkPolySpec s = FkPolySpecFromJson(spec);
  const auto engine_result = engine::fk::RunFkPoly(s);
  ASSERT_TRUE(engine_result.verdict.converged);
  Eigen::MatrixXd x(2, engine_result.uniform_random.size());
  for (std::size_t t = 0; t < engine_result.uniform_random.size(); ++t)
    x.col(t) << engine_result.uniform_random[t].tension_n,
        engine_result.uniform_random[t].cable_displacement_m;
  const json inputs = Table({"tension_n", "cable_displacement_m"}, x);
  // the table must hold exactly the chosen fits' abscissae
  std::set<std::string> used;
  for (const auto& c : result["chosen"]) used.insert(c["fit"]["x"].get<std::string>());
  json table = inputs;
  if (used.size() == 1) {
    const int keep = *used.begin() == "tension_n" ? 0 : 1;
    table["columns"] = {*used.begin()};
    for (auto& row : table["rows"]) row = {row[keep]};
  }
  const json answer = Predicted("fk_poly", result, table);
  ASSERT_EQ(answer["columns"].size(), result["chosen"].size());
  for (std::size_t j = 0; j < result["chosen"].size(); ++j) {
    const auto component =
        *engine::fk::ParsePoseComponent(result["chosen"][j]["y"].get<std::string>());
    // fk_poly's RMSE (engine/fk/fk_poly.cpp): the errors squared and summed in sample order
    double ss = 0.0;
    for (std::size_t t = 0; t < engine_result.uniform_random.size(); ++t) {
      const double e =
          answer["rows"][t][j].get<double>() - engine_result.uniform_random[t].pose[component];
      ss += e * e;
    }
    const double rmse = std::sqrt(ss / static_cast<double>(engine_result.uniform_random.size()));
    EXPECT_EQ(rmse, result["chosen"][j]["fit"]["rmse"]["uniform_random"].get<double>())
        << result["chosen"][j]["y"];
  }
  // a far-off abscissa whose polynomial overflows is refused, not answered with null
  json far = table;
  far["rows"] = {far["rows"][0], far["rows"][1]};
  for (auto& cell : far["rows"][1]) cell = 1e300;
  auto e = Refused("fk_poly", result, far);
  EXPECT_NE(e["/inputs/rows/1"].find("non-finite"), std::string::npos);
  // the range is the fit nodes' (0 to 85 N for tension on the uniform nodes)
  if (used.count("tension_n")) {
    const auto& columns = answer["training_range"]["columns"];
    const auto at = std::find(columns.begin(), columns.end(), "tension_n") - columns.begin();
    EXPECT_LE(answer["training_range"]["min"][at].get<double>(), 0.5);
    EXPECT_GE(answer["training_range"]["max"][at].get<double>(), 84.5);
  }
}

TEST(Predict, RefusalsNameTheField) {
  const json result = RunKind("nn_fk", json::parse(kNnSpec));
  const json names = result["weights"]["inputs"];
  const json good_row = {40.0, 40.0, 0.0, 0.0};
  auto table = [](json columns, json rows) {
    return json{{"columns", std::move(columns)}, {"rows", std::move(rows)}};
  };
  // a misnamed column
  json misnamed = names;
  misnamed[1] = "tension_18O_n";
  auto e = Refused("nn_fk", result, table(misnamed, {good_row}));
  EXPECT_NE(e["/inputs/columns/1"].find("\"tension_18O_n\" is not an input"), std::string::npos);
  EXPECT_NE(e["/inputs/columns"].find("misses the input tension_180_n"), std::string::npos);
  // a missing column, an extra one, a repeated one
  e = Refused("nn_fk", result, table({names[0], names[1], names[2]}, {{1.0, 2.0, 0.0}}));
  EXPECT_NE(e["/inputs/columns"].find("cable_displacement_180_m"), std::string::npos);
  json extra = names;
  extra.push_back("temperature_k");
  e = Refused("nn_fk", result, table(extra, {{1.0, 2.0, 0.0, 0.0, 3.0}}));
  EXPECT_TRUE(e.count("/inputs/columns/4"));
  json repeated = names;
  repeated.push_back(names[0]);
  e = Refused("nn_fk", result, table(repeated, {{1.0, 2.0, 0.0, 0.0, 3.0}}));
  EXPECT_NE(e["/inputs/columns/4"].find("repeats"), std::string::npos);
  // ragged rows, non-numeric and non-finite cells
  e = Refused("nn_fk", result, table(names, {good_row, {1.0, 2.0, 3.0}}));
  EXPECT_NE(e["/inputs/rows/1"].find("has 3 cells; the columns are 4"), std::string::npos);
  e = Refused("nn_fk", result, table(names, {good_row, {1.0, "2", 0.0, nullptr}}));
  EXPECT_EQ(e["/inputs/rows/1/1"], "must be a finite number");
  EXPECT_EQ(e["/inputs/rows/1/3"], "must be a finite number");
  e = Refused("nn_fk", result, table(names, {{1.0, INFINITY, 0.0, 0.0}}));
  EXPECT_EQ(e["/inputs/rows/0/1"], "must be a finite number");
  // too many rows, none, not a table, unknown fields
  json many = json::array();
  for (std::size_t i = 0; i <= kMaxPredictRows; ++i) many.push_back(good_row);
  e = Refused("nn_fk", result, table(names, many));
  EXPECT_NE(e["/inputs/rows"].find("has 10001 rows; one request takes 1 to 10000"),
            std::string::npos);
  e = Refused("nn_fk", result, table(names, json::array()));
  EXPECT_TRUE(e.count("/inputs/rows"));
  e = Refused("nn_fk", result, json::array());
  EXPECT_TRUE(e.count("/inputs"));
  json unknown = table(names, {good_row});
  unknown["units"] = "SI";
  e = Refused("nn_fk", result, unknown);
  EXPECT_TRUE(e.count("/inputs/units"));
  // an input past the float32 network's range
  e = Refused("nn_fk", result, table(names, {good_row, {1e300, 40.0, 0.0, 0.0}}));
  EXPECT_NE(e["/inputs/rows/1/0"].find("too far outside"), std::string::npos);
  // a kind that does not predict, and a result without a model
  e = Refused("boom_statics", json::object(), table(names, {good_row}));
  EXPECT_EQ(e["/kind"], "is boom_statics, not one of nn_fk and fk_poly");
  json broken = result;
  broken["weights"]["layers"][0]["biases"].push_back(1.0);
  e = Refused("nn_fk", broken, table(names, {good_row}));
  EXPECT_TRUE(e.count("/result/weights/layers/0"));
  e = Refused("fk_poly", json::object(), table({"tension_n"}, {{1.0}}));
  EXPECT_TRUE(e.count("/result/chosen"));
}

}  // namespace
}  // namespace cablessail::jobs
