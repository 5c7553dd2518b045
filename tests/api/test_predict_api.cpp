// POST /v1/jobs/{id}/predict over HTTP against the real binary and a real SQLite file: an nn_fk
// job re-predicts its validation set to the reported RMSEs bit for bit, an fk_poly job answers
// its chosen polynomials exactly; 404, 409 and 422 problems naming the field; and the read rules
// of GET /v1/jobs/{id} (a reader may predict, another project's job is a 404, no token a 401).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "engine/fit/polyfit.hpp"
#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/fk_training.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "tests/support/cli_token.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using testing::Body;
using testing::Post;
using testing::ServerProcess;
using testing::WaitFor;
namespace nn = engine::nn;

const json kNnJob = json::parse(R"({"kind": "nn_fk", "spec": {"boom": {"preset": "solar_cruiser"},
    "model": "cc", "samples": 300, "layers": 2, "nodes": 12, "epochs": 5, "batch_size": 32,
    "optimizer": "adam", "seed": 2}})");
const json kPolyJob = json::parse(R"({"kind": "fk_poly", "spec": {"boom": {"preset":
    "solar_cruiser"}, "model": "cc", "tension_n": {"points": 31}, "orders": [1, 2, 3, 4],
    "validation_points": 20}})");

std::string Submit(httplib::Client& c, const json& job, httplib::Headers headers = {}) {
  auto r = Post(c, "/v1/jobs", job, std::move(headers));
  EXPECT_TRUE(r && r->status == 202) << (r ? r->body : "no answer");
  return r && r->status == 202 ? Body(r)["id"].get<std::string>() : "";
}

httplib::Result Predict(httplib::Client& c, const std::string& id, const json& body,
                        httplib::Headers headers = {}) {
  return Post(c, "/v1/jobs/" + id + "/predict", body, std::move(headers));
}

// The problem's errors as path → message, after checking status and media type.
std::map<std::string, std::string> Problem(const httplib::Result& r, int status) {
  std::map<std::string, std::string> out;
  EXPECT_TRUE(r);
  if (!r) return out;
  EXPECT_EQ(r->status, status) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  for (const auto& e : Body(r).value("errors", json::array())) out[e["path"]] = e["message"];
  return out;
}

json Rows(const Eigen::MatrixXd& x) {
  json rows = json::array();
  for (Eigen::Index t = 0; t < x.cols(); ++t)
    rows.push_back(std::vector<double>(x.col(t).data(), x.col(t).data() + x.rows()));
  return rows;
}

class PredictApi : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  ServerProcess server{dir.File("predict.db")};
  httplib::Client c = server.Client();
};

TEST_F(PredictApi, NnFkJobRepredictsItsValidationSetToTheReportedRmseBitForBit) {
  const std::string id = Submit(c, kNnJob);
  ASSERT_EQ(WaitFor(c, id, {"succeeded", "failed"})["state"], "succeeded");
  const json result = Body(c.Get(("/v1/jobs/" + id + "/result").c_str()));
  const json job = Body(c.Get(("/v1/jobs/" + id).c_str()));
  // the held-out split of the training data set, generated again from the stored spec
  const json& spec = job["spec"];
  nn::FkDatasetOptions o;
  o.boom = jobs::BoomFromJson(spec["boom"]);
  o.model = jobs::ModelFromJson(spec["model"]);
  o.tension_min_n = spec["tension_min_n"];
  o.tension_max_n = spec["tension_max_n"];
  o.samples = spec["samples"];
  o.seed = nn::DeriveSeed(spec["seed"].get<std::uint64_t>(), 0);
  const auto data = nn::GenerateFkDataset(o);
  const int validation = result["dataset"]["validation"];
  const Eigen::MatrixXd x = data.inputs.rightCols(validation);
  auto r =
      Predict(c, id, {{"inputs", {{"columns", result["weights"]["inputs"]}, {"rows", Rows(x)}}}});
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/json");
  const json answer = Body(r);
  EXPECT_EQ(answer["job"], id);
  EXPECT_EQ(answer["kind"], "nn_fk");
  EXPECT_EQ(answer["columns"], result["weights"]["outputs"]);
  ASSERT_EQ(answer["rows"].size(), static_cast<std::size_t>(validation));
  Eigen::MatrixXd y(7, validation);
  for (int t = 0; t < validation; ++t)
    for (int i = 0; i < 7; ++i) y(i, t) = answer["rows"][t][i].get<double>();
  const auto rmse = nn::PoseRmse(y, data.outputs.rightCols(validation));
  for (int i = 0; i < 7; ++i) {
    const std::string name(nn::kFkOutputNames[i]);
    EXPECT_EQ(rmse.per_output[i], result["validation_rmse"]["uniform_random"][name].get<double>())
        << name;
  }
  // the training data lie inside the training range: no held-out pose is far outside it
  EXPECT_EQ(answer["training_range"]["min"], result["weights"]["training_range"]["min"]);
}

TEST_F(PredictApi, FkPolyJobAnswersItsChosenPolynomialsAndFlagsTheRange) {
  const std::string id = Submit(c, kPolyJob);
  ASSERT_EQ(WaitFor(c, id, {"succeeded", "failed"})["state"], "succeeded");
  const json result = Body(c.Get(("/v1/jobs/" + id + "/result").c_str()));
  std::vector<std::string> columns;
  for (const auto& ch : result["chosen"]) {
    const std::string x = ch["fit"]["x"];
    if (std::find(columns.begin(), columns.end(), x) == columns.end()) columns.push_back(x);
  }
  json rows = json::array();
  for (double t : {0.0, 12.5, 40.0, 84.9, 120.0}) {
    json row = json::array();
    for (const auto& name : columns) row.push_back(name == "tension_n" ? t : t * 1e-4);
    rows.push_back(row);
  }
  auto r = Predict(c, id, {{"inputs", {{"columns", columns}, {"rows", rows}}}});
  ASSERT_TRUE(r && r->status == 200) << (r ? r->body : "no answer");
  const json answer = Body(r);
  ASSERT_EQ(answer["columns"].size(), result["chosen"].size());
  for (std::size_t j = 0; j < result["chosen"].size(); ++j) {
    const auto& fit = result["chosen"][j]["fit"];
    const auto k =
        std::find(columns.begin(), columns.end(), fit["x"].get<std::string>()) - columns.begin();
    const auto coefficients = fit["coefficients"].get<std::vector<double>>();
    for (std::size_t t = 0; t < rows.size(); ++t) {
      EXPECT_EQ(answer["rows"][t][j].get<double>(),
                engine::EvaluatePolynomial(coefficients, rows[t][k].get<double>()));
    }
  }
  if (std::find(columns.begin(), columns.end(), "tension_n") != columns.end()) {
    const json& last = answer["outside_training_range"][4];  // 120 N: past the 85 N nodes
    EXPECT_NE(std::find(last.begin(), last.end(), "tension_n"), last.end()) << last;
    EXPECT_EQ(answer["outside_training_range"][1], json::array());
  }
}

TEST_F(PredictApi, ProblemsNameTheField) {
  const std::string nn_id = Submit(c, kNnJob);
  const std::string statics_id =
      Submit(c, json::parse(R"({"kind": "boom_statics", "spec": {"boom": {"preset":
          "solar_cruiser"}, "model": "ccsub", "tendons": [{"routing": "direct", "angle_deg": 0,
          "tension_n": 40}]}})"));
  ASSERT_EQ(WaitFor(c, nn_id, {"succeeded", "failed"})["state"], "succeeded");
  ASSERT_EQ(WaitFor(c, statics_id, {"succeeded", "failed"})["state"], "succeeded");
  const json names = {"tension_0_n", "tension_180_n", "cable_displacement_0_m",
                      "cable_displacement_180_m"};
  const json row = {40, 40, 0, 0};
  const auto body = [](json columns, json rows) {
    return json{{"inputs", {{"columns", std::move(columns)}, {"rows", std::move(rows)}}}};
  };
  auto e = Problem(Predict(c, "j0000000000000000000000000", body(names, {row})), 404);
  e = Problem(Predict(c, statics_id, body(names, {row})), 422);
  EXPECT_EQ(e["/kind"], "is boom_statics, not one of nn_fk and fk_poly");
  json misnamed = names;
  misnamed[0] = "tension_zero_n";
  e = Problem(Predict(c, nn_id, body(misnamed, {row})), 422);
  EXPECT_NE(e["/inputs/columns/0"].find("\"tension_zero_n\" is not an input"), std::string::npos);
  EXPECT_NE(e["/inputs/columns"].find("misses the input tension_0_n"), std::string::npos);
  e = Problem(Predict(c, nn_id, body(names, {row, {1, 2}})), 422);
  EXPECT_EQ(e["/inputs/rows/1"], "has 2 cells; the columns are 4");
  e = Problem(Predict(c, nn_id, body(names, {{1, "x", 0, 0}})), 422);
  EXPECT_EQ(e["/inputs/rows/0/1"], "must be a finite number");
  e = Problem(Predict(c, nn_id, body(names, json(10001, row))), 422);
  EXPECT_EQ(e["/inputs/rows"], "has 10001 rows; one request takes 1 to 10000");
  e = Problem(Predict(c, nn_id, {{"input", body(names, {row})["inputs"]}}), 422);
  EXPECT_TRUE(e.count("/input") && e.count("/inputs"));
  // JSON only (the middleware's 415), as every JSON route
  auto r =
      c.Post(("/v1/jobs/" + nn_id + "/predict").c_str(), body(names, {row}).dump(), "text/plain");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 415);
}

TEST(PredictApiStates, AJobWithoutAResultIsAConflictNamingTheState) {
  cablessail::testing::TempDir dir;
  ServerProcess idle(dir.File("idle.db"), {"--workers", "0"});  // jobs stay queued
  httplib::Client c = idle.Client();
  const std::string id = Submit(c, kNnJob);
  auto r = Predict(c, id, {{"inputs", {{"columns", {"tension_0_n"}}, {"rows", {{1}}}}}});
  const auto e = Problem(r, 409);
  EXPECT_EQ(e.at("/state"), "is queued, not succeeded");
  EXPECT_EQ(r->get_header_value("Retry-After"), "1");
}

std::string Token(const std::string& db, const std::string& user, const std::string& project,
                  const std::string& role) {
  return testing::CreateToken(db, user, project, role);
}

TEST(PredictApiAuth, ReadersOfTheProjectPredictOthersSeeNoJob) {
  cablessail::testing::TempDir dir;
  const std::string db = dir.File("team.db");
  ServerProcess server(db, {"--auth", "required"});
  httplib::Client c = server.Client();
  const auto bearer = [](const std::string& t) {
    return httplib::Headers{{"Authorization", "Bearer " + t}};
  };
  const std::string writer = Token(db, "walt", "p1", "writer"),
                    reader = Token(db, "rita", "p1", "reader"),
                    other = Token(db, "otto", "p2", "admin");
  const std::string id = Submit(c, kPolyJob, bearer(writer));
  json state;
  for (int i = 0; i < 3000; ++i) {
    state = Body(c.Get(("/v1/jobs/" + id).c_str(), bearer(writer)));
    if (state["state"] == "succeeded" || state["state"] == "failed") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(state["state"], "succeeded");
  const json result = Body(c.Get(("/v1/jobs/" + id + "/result").c_str(), bearer(writer)));
  json columns = json::array();
  for (const auto& ch : result["chosen"]) {
    if (std::find(columns.begin(), columns.end(), ch["fit"]["x"]) == columns.end())
      columns.push_back(ch["fit"]["x"]);
  }
  const json body = {{"inputs", {{"columns", columns}, {"rows", {json(columns.size(), 0.001)}}}}};
  auto r = Predict(c, id, body, bearer(reader));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  Problem(Predict(c, id, body, bearer(other)), 404);
  r = Predict(c, id, body);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 401);
}

}  // namespace
}  // namespace cablessail
