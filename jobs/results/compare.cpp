#include "jobs/results/compare.hpp"

#include <map>
#include <set>

#include "jobs/core/csv.hpp"
#include "jobs/core/schema.hpp"

namespace cablessail::jobs {
namespace {

// Leaves of a spec by JSON pointer; arrays of scalars are one leaf (a whole series differs).
void Flatten(const json& v, const std::string& pointer, std::map<std::string, json>& out) {
  if (v.is_object() && !v.empty()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      Flatten(it.value(), JsonPointerAppend(pointer, it.key()), out);
    }
  } else if (v.is_array() && !v.empty() && !IsScalarArray(v)) {
    for (size_t i = 0; i < v.size(); ++i) Flatten(v[i], pointer + "/" + std::to_string(i), out);
  } else {
    out[pointer] = v;
  }
}

json At(const json& doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  return doc.contains(p) ? doc.at(p) : json(nullptr);
}

}  // namespace

std::vector<std::pair<std::string, json>> KeyResults(const std::string& kind, const json& result) {
  std::vector<std::pair<std::string, json>> out;
  if (!result.is_object()) return out;
  if (kind == "mission_check") {
    json loss = nullptr;
    const json binding = At(result, "/binding/pitch_yaw");
    for (const auto& c : result.value("pitch_yaw", json::array())) {
      if (c.value("case", json(nullptr)) == binding)
        loss = c.value("normal_force_loss_pct", json());
    }
    for (const char* p : {"/required_tension_n", "/cable_displacement_m", "/boom_displacement_m",
                          "/required_twist_deg"}) {
      out.emplace_back(p, At(result, p));
    }
    out.emplace_back("/pitch_yaw/<binding>/normal_force_loss_pct", loss);
    out.emplace_back("/binding/pitch_yaw", binding);
    out.emplace_back("/binding/roll", At(result, "/binding/roll"));
    out.emplace_back("/outcome", At(result, "/outcome"));
    return out;
  }
  for (auto it = result.begin(); it != result.end(); ++it) {
    if (it.value().is_primitive()) out.emplace_back(JsonPointerAppend("", it.key()), it.value());
  }
  return out;
}

json CompareJobs(const std::vector<JobRecord>& jobs,
                 const std::vector<std::optional<json>>& results) {
  json ids = json::array(), kinds = json::array(), hashes = json::array();
  std::vector<std::map<std::string, json>> leaves(jobs.size());
  std::set<std::string> pointers;
  for (size_t i = 0; i < jobs.size(); ++i) {
    ids.push_back(jobs[i].id);
    kinds.push_back(jobs[i].kind);
    hashes.push_back(jobs[i].spec_hash);
    Flatten(json::parse(jobs[i].spec), "", leaves[i]);
    for (const auto& [p, v] : leaves[i]) pointers.insert(p);
  }
  json diffs = json::array();
  for (const auto& p : pointers) {
    json values = json::array();
    bool differ = false;
    for (size_t i = 0; i < jobs.size(); ++i) {
      const auto it = leaves[i].find(p);
      values.push_back(it == leaves[i].end() ? json(nullptr) : it->second);
      if (i > 0 && values[i] != values[0]) differ = true;
    }
    if (differ) diffs.push_back({{"pointer", "/spec" + p}, {"values", values}});
  }
  // Key numbers in the order the first job's kind lists them, then any the others add.
  std::vector<std::string> order;
  std::map<std::string, std::vector<json>> key_values;
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!results[i]) continue;
    for (auto& [p, v] : KeyResults(jobs[i].kind, *results[i])) {
      auto& column = key_values[p];
      if (column.empty()) {
        order.push_back(p);
        column.assign(jobs.size(), nullptr);
      }
      column[i] = v;
    }
  }
  json keys = json::array();
  for (const auto& p : order)
    keys.push_back({{"pointer", "/result" + p}, {"values", key_values[p]}});
  bool same_hash = true;
  for (const auto& h : hashes) same_hash = same_hash && h == hashes[0];
  return {{"ids", ids},
          {"kinds", kinds},
          {"spec_hashes", hashes},
          {"same_spec_hash", same_hash},
          {"spec_differences", diffs},
          {"key_results", keys}};
}

json JobRequestJson(const JobRecord& job) {
  json request = {{"kind", job.kind}, {"spec", json::parse(job.spec)}};
  if (job.name) request["name"] = *job.name;
  const json tags = json::parse(job.tags);
  if (!tags.empty()) request["tags"] = tags;
  return request;
}

}  // namespace cablessail::jobs
