// Predictions from stored estimator results (jobs/kinds/predict.hpp): JSON -> model -> one
// engine call -> JSON.
#include "jobs/kinds/predict.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "engine/fit/polyfit.hpp"
#include "jobs/kinds/nn_json.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;

// Errors reported about one request's inputs at most (a 10,000-row table of strings would
// otherwise answer with 40,000 of them).
constexpr std::size_t kMaxErrors = 20;

struct Estimator {
  std::vector<std::string> inputs, outputs;
  std::vector<double> lo, hi;  // per input, the training data's range; empty when unknown
  std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)> predict;  // inputs × n -> outputs × n
  // Whether value v of input k can be evaluated (null: any finite value can).
  std::function<bool(std::size_t k, double v)> representable;
};

std::optional<Estimator> NnEstimator(const json& result, FieldErrors& errors) {
  if (!result.is_object() || !result.contains("weights")) {
    errors.push_back({"/result/weights", "is missing: the result holds no network"});
    return std::nullopt;
  }
  FieldErrors weight_errors;
  auto model = NetworkFromJson(result["weights"], weight_errors);
  for (auto& e : weight_errors) errors.push_back({"/result/weights" + e.path, e.message});
  if (!model) return std::nullopt;
  Estimator e;
  const auto& sizes = model->net.layer_sizes();
  e.inputs = model->input_names;
  e.outputs = model->output_names;
  for (int i = static_cast<int>(e.inputs.size()); i < sizes.front(); ++i)
    e.inputs.push_back("input_" + std::to_string(i));
  for (int i = static_cast<int>(e.outputs.size()); i < sizes.back(); ++i)
    e.outputs.push_back("output_" + std::to_string(i));
  if (model->input_min.size() == sizes.front()) {
    e.lo.assign(model->input_min.data(), model->input_min.data() + sizes.front());
    e.hi.assign(model->input_max.data(), model->input_max.data() + sizes.front());
  }
  // The network runs in float: a standardised input past float's range would be infinite.
  e.representable = [mean = model->input.mean, scale = model->input.scale](std::size_t k,
                                                                           double v) {
    return std::isfinite(static_cast<float>((v - mean(k)) / scale(k)));
  };
  e.predict = [m = std::move(*model)](const Eigen::MatrixXd& x) { return m.Predict(x); };
  return e;
}

// The least and greatest value of column `name` in the fit data of node set `nodes`
// (result.data[].table), widened into [lo, hi].
void WidenByFitData(const json& result, const std::string& nodes, const std::string& name,
                    double& lo, double& hi) {
  for (const auto& set : result.value("data", json::array())) {
    if (set.value("nodes", "") != nodes) continue;
    const auto& columns = set.at("table").at("columns");
    const auto at = std::find(columns.begin(), columns.end(), name);
    if (at == columns.end()) continue;
    const auto index = static_cast<std::size_t>(at - columns.begin());
    for (const auto& row : set.at("table").at("rows")) {
      lo = std::min(lo, row.at(index).get<double>());
      hi = std::max(hi, row.at(index).get<double>());
    }
  }
}

std::optional<Estimator> PolyEstimator(const json& result, FieldErrors& errors) {
  Estimator e;
  std::vector<std::vector<double>> coefficients;
  std::vector<int> column;  // per output, its input column
  try {
    const auto& chosen = result.at("chosen");
    if (!chosen.is_array() || chosen.empty()) throw std::invalid_argument("no chosen fits");
    for (const auto& c : chosen) {
      const auto& fit = c.at("fit");
      const std::string x = fit.at("x").get<std::string>();
      auto at = std::find(e.inputs.begin(), e.inputs.end(), x);
      if (at == e.inputs.end()) {
        e.inputs.push_back(x);
        e.lo.push_back(INFINITY);
        e.hi.push_back(-INFINITY);
        at = e.inputs.end() - 1;
      }
      const auto index = static_cast<std::size_t>(at - e.inputs.begin());
      WidenByFitData(result, fit.at("nodes").get<std::string>(), x, e.lo[index], e.hi[index]);
      column.push_back(static_cast<int>(index));
      e.outputs.push_back(c.at("y").get<std::string>());
      coefficients.push_back(fit.at("coefficients").get<std::vector<double>>());
      if (coefficients.back().empty()) throw std::invalid_argument("no coefficients");
    }
  } catch (const std::exception&) {
    errors.push_back({"/result/chosen", "does not hold the chosen fits of an fk_poly result"});
    return std::nullopt;
  }
  for (std::size_t i = 0; i < e.inputs.size(); ++i) {
    if (!(e.lo[i] <= e.hi[i])) {  // no fit data for it: the range is unknown
      e.lo.clear();
      e.hi.clear();
      break;
    }
  }
  e.predict = [coefficients, column](const Eigen::MatrixXd& x) {
    Eigen::MatrixXd y(coefficients.size(), x.cols());
    for (Eigen::Index t = 0; t < x.cols(); ++t) {
      for (std::size_t j = 0; j < coefficients.size(); ++j)
        y(j, t) = engine::EvaluatePolynomial(coefficients[j], x(column[j], t));
    }
    return y;
  };
  return e;
}

std::string Joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The request's columns: for each, its index among the estimator's inputs (-1 when it is not one).
std::vector<int> ReadColumns(const json& columns, const Estimator& e, const std::string& path,
                             FieldErrors& errors) {
  std::vector<int> index;
  if (!columns.is_array()) {
    errors.push_back(
        {path, "must be an array of the model's input names (" + Joined(e.inputs) + ")"});
    return index;
  }
  std::vector<bool> seen(e.inputs.size(), false);
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const std::string at = path + "/" + std::to_string(i);
    const auto& c = columns[i];
    const auto it = c.is_string()
                        ? std::find(e.inputs.begin(), e.inputs.end(), c.get<std::string>())
                        : e.inputs.end();
    const int k = static_cast<int>(it - e.inputs.begin());
    index.push_back(it == e.inputs.end() ? -1 : k);
    if (it == e.inputs.end()) {
      errors.push_back({at, (c.is_string() ? "\"" + c.get<std::string>() + "\" is not an input"
                                           : std::string("must be an input name")) +
                                " of this model; its inputs are " + Joined(e.inputs)});
    } else if (seen[k]) {
      errors.push_back({at, "repeats the column " + e.inputs[k]});
    } else {
      seen[k] = true;
    }
  }
  for (std::size_t k = 0; k < e.inputs.size(); ++k) {
    if (!seen[k]) errors.push_back({path, "misses the input " + e.inputs[k]});
  }
  return index;
}

// The rows as a matrix of the estimator's inputs × rows, or errors.
std::optional<Eigen::MatrixXd> ReadInputs(const json& inputs, const Estimator& e,
                                          const std::string& path, FieldErrors& errors) {
  if (!inputs.is_object()) {
    errors.push_back({path, "must be an object {\"columns\": [...], \"rows\": [[...], ...]}"});
    return std::nullopt;
  }
  for (const auto& [key, value] : inputs.items()) {
    if (key != "columns" && key != "rows")
      errors.push_back({path + "/" + key, "is not a field of the inputs (columns, rows)"});
  }
  const std::size_t before = errors.size();
  const auto index = ReadColumns(inputs.value("columns", json()), e, path + "/columns", errors);
  const json& rows = inputs.value("rows", json());
  if (!rows.is_array() || rows.empty() || rows.size() > kMaxPredictRows) {
    errors.push_back({path + "/rows", rows.is_array() ? "has " + std::to_string(rows.size()) +
                                                            " rows; one request takes 1 to " +
                                                            std::to_string(kMaxPredictRows)
                                                      : "must be an array of rows"});
    return std::nullopt;
  }
  if (errors.size() != before) return std::nullopt;
  Eigen::MatrixXd x(e.inputs.size(), rows.size());
  for (std::size_t t = 0; t < rows.size() && errors.size() < kMaxErrors; ++t) {
    const std::string at = path + "/rows/" + std::to_string(t);
    const auto& row = rows[t];
    if (!row.is_array() || row.size() != index.size()) {
      errors.push_back({at, row.is_array()
                                ? "has " + std::to_string(row.size()) + " cells; the columns are " +
                                      std::to_string(index.size())
                                : "must be an array of numbers"});
      continue;
    }
    for (std::size_t j = 0; j < row.size(); ++j) {
      if (!row[j].is_number() || !std::isfinite(row[j].get<double>())) {
        errors.push_back({at + "/" + std::to_string(j), "must be a finite number"});
      } else if (e.representable && !e.representable(index[j], row[j].get<double>())) {
        errors.push_back({at + "/" + std::to_string(j),
                          "lies too far outside the training range for the float32 network"});
      } else {
        x(index[j], t) = row[j].get<double>();
      }
    }
  }
  if (errors.size() != before) return std::nullopt;
  return x;
}

Problem Invalid(std::string detail, FieldErrors errors) {
  return MakeProblem(Code::kUnprocessable, std::move(detail), std::move(errors));
}

}  // namespace

bool IsEstimatorKind(const std::string& kind) { return kind == "nn_fk" || kind == "fk_poly"; }
const char* EstimatorKinds() { return "nn_fk and fk_poly"; }

std::variant<json, Problem> PredictFromResult(const std::string& kind, const json& result,
                                              const json& inputs, const std::string& inputs_path) {
  if (!IsEstimatorKind(kind)) {
    return Invalid("a " + kind + " job does not predict; " + EstimatorKinds() + " jobs do",
                   {{"/kind", "is " + kind + ", not one of " + EstimatorKinds()}});
  }
  FieldErrors errors;
  auto e = kind == "nn_fk" ? NnEstimator(result, errors) : PolyEstimator(result, errors);
  if (!e) return Invalid("the stored result holds no loadable " + kind + " model", errors);
  const auto x = ReadInputs(inputs, *e, inputs_path, errors);
  if (!x) return Invalid("the inputs cannot be predicted; see errors", errors);
  const Eigen::MatrixXd y = e->predict(*x);
  json rows = json::array(), outside = json::array();
  for (Eigen::Index t = 0; t < y.cols(); ++t) {
    if (!y.col(t).allFinite() && errors.size() < kMaxErrors) {
      errors.push_back({inputs_path + "/rows/" + std::to_string(t),
                        "gives a non-finite prediction (an input far outside the training range)"});
    }
    rows.push_back(std::vector<double>(y.col(t).data(), y.col(t).data() + y.rows()));
    json flags = json::array();
    for (std::size_t k = 0; k < e->lo.size(); ++k) {
      if ((*x)(k, t) < e->lo[k] || (*x)(k, t) > e->hi[k]) flags.push_back(e->inputs[k]);
    }
    outside.push_back(e->lo.empty() ? json(nullptr) : std::move(flags));  // null: range unknown
  }
  if (!errors.empty()) return Invalid("the inputs cannot be predicted; see errors", errors);
  const json range =
      e->lo.empty() ? json(nullptr) : json{{"columns", e->inputs}, {"min", e->lo}, {"max", e->hi}};
  return json{{"kind", kind},
              {"columns", e->outputs},
              {"rows", std::move(rows)},
              {"outside_training_range", std::move(outside)},
              {"training_range", range}};
}

}  // namespace cablessail::jobs
