#include "jobs/kinds/nn_json.hpp"

#include <cmath>

namespace cablessail::jobs {
namespace {

using json = nlohmann::json;

json ScalingToJson(const engine::nn::Standardizer& s) {
  return {{"mean", std::vector<double>(s.mean.data(), s.mean.data() + s.mean.size())},
          {"scale", std::vector<double>(s.scale.data(), s.scale.data() + s.scale.size())}};
}

bool FiniteNumbers(const json& a, std::size_t size) {
  if (!a.is_array() || a.size() != size) return false;
  for (const auto& v : a) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
  }
  return true;
}

std::optional<engine::nn::Standardizer> ScalingFromJson(const json& j, std::size_t size,
                                                        const std::string& path,
                                                        engine::FieldErrors& errors) {
  if (!j.is_object() || !FiniteNumbers(j.value("mean", json()), size) ||
      !FiniteNumbers(j.value("scale", json()), size)) {
    errors.push_back(
        {path, "must have mean and scale arrays of " + std::to_string(size) + " finite numbers"});
    return std::nullopt;
  }
  engine::nn::Standardizer s;
  const auto mean = j["mean"].get<std::vector<double>>();
  const auto scale = j["scale"].get<std::vector<double>>();
  s.mean = Eigen::Map<const Eigen::VectorXd>(mean.data(), size);
  s.scale = Eigen::Map<const Eigen::VectorXd>(scale.data(), size);
  if ((s.scale.array() <= 0).any()) {
    errors.push_back({path + "/scale", "must be > 0"});
    return std::nullopt;
  }
  return s;
}

// Optional feature names: none, or one string per feature.
std::vector<std::string> Names(const json& j, std::size_t size, const std::string& path,
                               engine::FieldErrors& errors) {
  std::vector<std::string> names;
  if (j.is_array() && j.empty()) return names;
  bool ok = j.is_array() && j.size() == size;
  for (std::size_t i = 0; ok && i < size; ++i) ok = j[i].is_string();
  if (!ok) {
    errors.push_back({path, "must be " + std::to_string(size) + " strings"});
    return names;
  }
  return j.get<std::vector<std::string>>();
}

}  // namespace

json NetworkToJson(const NetworkModel& model) {
  json layers = json::array();
  for (int l = 0; l < model.net.layers(); ++l) {
    const auto w = model.net.Weight(l);
    const auto b = model.net.Bias(l);
    json rows = json::array();
    for (Eigen::Index i = 0; i < w.rows(); ++i) {
      json row = json::array();
      for (Eigen::Index j = 0; j < w.cols(); ++j) row.push_back(static_cast<double>(w(i, j)));
      rows.push_back(std::move(row));
    }
    json biases = json::array();
    for (Eigen::Index i = 0; i < b.size(); ++i) biases.push_back(static_cast<double>(b(i)));
    layers.push_back({{"weights", std::move(rows)}, {"biases", std::move(biases)}});
  }
  json out = {{"format", "cablessail.mlp/1"},
              {"scalar", "float32"},
              {"activation", "relu"},
              {"output_activation", "linear"},
              {"layer_sizes", model.net.layer_sizes()},
              {"inputs", model.input_names},
              {"outputs", model.output_names},
              {"input_scaling", ScalingToJson(model.input)},
              {"output_scaling", ScalingToJson(model.output)},
              {"layers", std::move(layers)}};
  const auto n = static_cast<Eigen::Index>(model.net.layer_sizes().front());
  if (model.input_min.size() == n && model.input_max.size() == n) {
    const auto& lo = model.input_min;
    const auto& hi = model.input_max;
    out["training_range"] = {{"min", std::vector<double>(lo.data(), lo.data() + n)},
                             {"max", std::vector<double>(hi.data(), hi.data() + n)}};
  }
  return out;
}

std::optional<NetworkModel> NetworkFromJson(const json& weights, engine::FieldErrors& errors) {
  const std::size_t before = errors.size();
  if (!weights.is_object() || weights.value("format", "") != "cablessail.mlp/1") {
    errors.push_back({"/format", "must be \"cablessail.mlp/1\""});
    return std::nullopt;
  }
  if (weights.value("activation", "") != "relu" ||
      weights.value("output_activation", "") != "linear") {
    errors.push_back({"/activation", "only relu hidden layers with a linear output are known"});
  }
  const json sizes_json = weights.value("layer_sizes", json());
  std::vector<int> sizes;
  if (sizes_json.is_array() && sizes_json.size() >= 2) {
    for (const auto& s : sizes_json) {
      if (!s.is_number_integer() || s.get<long>() < 1 || s.get<long>() > 100000) {
        sizes.clear();
        break;
      }
      sizes.push_back(s.get<int>());
    }
  }
  if (sizes.empty()) {
    errors.push_back({"/layer_sizes", "must list at least 2 positive layer sizes"});
    return std::nullopt;
  }
  NetworkModel model{engine::nn::Mlp<float>(sizes), {}, {}, {}, {}, {}, {}};
  const json layers = weights.value("layers", json());
  if (!layers.is_array() || layers.size() + 1 != sizes.size()) {
    errors.push_back({"/layers", "must have " + std::to_string(sizes.size() - 1) + " layers"});
    return std::nullopt;
  }
  auto& p = model.net.parameters();
  Eigen::Index offset = 0;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const std::string path = "/layers/" + std::to_string(l);
    const json& w = layers[l].value("weights", json());
    const json& b = layers[l].value("biases", json());
    const std::size_t out = sizes[l + 1], in = sizes[l];
    bool ok = w.is_array() && w.size() == out && FiniteNumbers(b, out);
    for (std::size_t i = 0; ok && i < out; ++i) ok = FiniteNumbers(w[i], in);
    if (!ok) {
      errors.push_back({path, "must have weights " + std::to_string(out) + " × " +
                                  std::to_string(in) + " and " + std::to_string(out) +
                                  " biases, all finite"});
      return std::nullopt;
    }
    // Column-major W_l then b_l, as engine::nn::Mlp lays them out.
    for (std::size_t j = 0; j < in; ++j)
      for (std::size_t i = 0; i < out; ++i) p(offset++) = w[i][j].get<float>();
    for (std::size_t i = 0; i < out; ++i) p(offset++) = b[i].get<float>();
  }
  auto in_scaling = ScalingFromJson(weights.value("input_scaling", json()), sizes.front(),
                                    "/input_scaling", errors);
  auto out_scaling = ScalingFromJson(weights.value("output_scaling", json()), sizes.back(),
                                     "/output_scaling", errors);
  model.input_names =
      Names(weights.value("inputs", json::array()), sizes.front(), "/inputs", errors);
  model.output_names =
      Names(weights.value("outputs", json::array()), sizes.back(), "/outputs", errors);
  const json range = weights.value("training_range", json());
  if (!range.is_null()) {
    if (!range.is_object() || !FiniteNumbers(range.value("min", json()), sizes.front()) ||
        !FiniteNumbers(range.value("max", json()), sizes.front())) {
      errors.push_back({"/training_range", "must have min and max arrays of " +
                                               std::to_string(sizes.front()) + " finite numbers"});
    } else {
      const auto lo = range["min"].get<std::vector<double>>();
      const auto hi = range["max"].get<std::vector<double>>();
      model.input_min = Eigen::Map<const Eigen::VectorXd>(lo.data(), sizes.front());
      model.input_max = Eigen::Map<const Eigen::VectorXd>(hi.data(), sizes.front());
    }
  }
  if (errors.size() != before || !in_scaling || !out_scaling) return std::nullopt;
  model.input = *in_scaling;
  model.output = *out_scaling;
  return model;
}

}  // namespace cablessail::jobs
