// A sweep's definition as stored (JSON text in the sweep row) and read back.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "jobs/sweep/sweep.hpp"
#include "jobs/sweep/sweep_expand.hpp"

namespace cablessail::jobs {

std::string_view SweepModeName(SweepMode mode) { return kSweepModeNames.Name(mode); }

json SweepDefinition::ToJson() const {
  json axes_json = json::array();
  for (const auto& a : axes) {
    json aj = {{"path", a.path}};
    if (a.range) {
      aj["range"] = {{"from", a.range->from}, {"to", a.range->to}, {"spacing", a.range->spacing}};
      if (a.range->points > 0) aj["range"]["points"] = a.range->points;
    }
    if (a.distribution) aj["distribution"] = DistributionJson(*a.distribution);
    if (mode != SweepMode::kSample || (!a.range && !a.distribution)) aj["values"] = a.values;
    axes_json.push_back(std::move(aj));
  }
  json collect_json = json::object();
  for (const auto& [name, pointer] : collect) collect_json[name] = pointer;
  json j = {{"kind", kind},
            {"base", base},
            {"axes", axes_json},
            {"mode", kSweepModeNames.Name(mode)},
            {"collect", collect_json},
            {"reuse", reuse ? "if_succeeded" : "never"},
            {"max_parallel", max_parallel ? json(*max_parallel) : json(nullptr)},
            {"name", name ? json(*name) : json(nullptr)},
            {"tags", tags}};
  if (mode == SweepMode::kSample) {
    j["samples"] = PointCount();
    j["sample_batches"] = sample_batches;
    j["seed"] = seed;
    j["sampling"] = kSamplingNames.Name(sampling);
  }
  if (mode == SweepMode::kGrid) j["grid_blocks"] = grid_blocks;
  return j;
}

SweepDefinition SweepDefinition::FromJson(const json& j) {
  SweepDefinition d;
  d.kind = j.at("kind").get<std::string>();
  d.base = j.at("base");
  d.mode = kSweepModeNames.Parse(j.at("mode").get<std::string>()).value_or(SweepMode::kGrid);
  for (const auto& aj : j.at("axes")) {
    SweepAxis a;
    a.path = aj.at("path").get<std::string>();
    if (aj.contains("values")) a.values = aj["values"].get<std::vector<json>>();
    if (aj.contains("range")) {
      AxisRange r;
      r.from = aj["range"].at("from").get<double>();
      r.to = aj["range"].at("to").get<double>();
      r.spacing = aj["range"].value("spacing", "uniform");
      r.points = aj["range"].value("points", 0);
      a.range = r;
    }
    if (aj.contains("distribution")) {
      engine::FieldErrors ignored;  // the stored form was checked when the sweep was made
      a.distribution = ParseDistribution(aj["distribution"], "", ignored);
    }
    d.axes.push_back(std::move(a));
  }
  for (auto it = j.at("collect").begin(); it != j.at("collect").end(); ++it) {
    d.collect.emplace_back(it.key(), it.value().get<std::string>());
  }
  d.reuse = j.value("reuse", "if_succeeded") == "if_succeeded";
  if (j.contains("max_parallel") && !j["max_parallel"].is_null()) {
    d.max_parallel = j["max_parallel"].get<int>();
  }
  if (j.contains("name") && !j["name"].is_null()) d.name = j["name"].get<std::string>();
  d.tags = j.value("tags", std::vector<std::string>{});
  if (d.mode == SweepMode::kSample) {
    d.sample_batches = j.at("sample_batches").get<std::vector<int>>();
    d.seed = j.at("seed").get<std::uint64_t>();
    // (a stored sweep without a known sampling name reads as a Latin hypercube)
    d.sampling = kSamplingNames.Parse(j.value("sampling", "")).value_or(Sampling::kLatinHypercube);
  }
  if (d.mode == SweepMode::kGrid) {
    d.grid_blocks = j.at("grid_blocks").get<std::vector<std::vector<std::pair<int, int>>>>();
  }
  return d;
}

}  // namespace cablessail::jobs
