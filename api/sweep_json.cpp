#include "api/sweep_json.hpp"

#include "jobs/core/csv.hpp"

namespace cablessail::api {

namespace {

using nlohmann::json;

// Points by state, each under its state's name.
json CountsJson(const jobs::SweepCounts& c) {
  using jobs::JobState;
  json counts = json::object();
  for (const JobState state : jobs::kJobStates) {
    const std::int64_t n = state == JobState::kQueued      ? c.queued
                           : state == JobState::kRunning   ? c.running
                           : state == JobState::kSucceeded ? c.succeeded
                           : state == JobState::kFailed    ? c.failed
                                                           : c.cancelled;
    counts[std::string(jobs::StateName(state))] = n;
  }
  return counts;
}

}  // namespace

nlohmann::json SweepToJson(const jobs::SweepRecord& sweep, int parallel) {
  using nlohmann::json;
  const json definition = json::parse(sweep.definition);
  const auto& c = sweep.counts;
  const std::string state = jobs::SweepState(c, sweep.cancel_requested);
  const auto eta = jobs::SweepEtaSeconds(c, parallel);
  const bool live = c.queued + c.running > 0;
  const std::string self = "/v1/sweeps/" + sweep.id;
  json j = {
      {"id", sweep.id},
      {"kind", sweep.kind},
      {"name", sweep.name ? json(*sweep.name) : json(nullptr)},
      {"tags", json::parse(sweep.tags)},
      {"state", state},
      {"points", sweep.points},
      {"counts", CountsJson(c)},
      {"reused", c.reused},
      {"progress", jobs::SweepFraction(c)},
      {"eta_s", eta ? json(*eta) : json(nullptr)},
      {"mean_child_s", c.mean_child_s > 0 ? json(c.mean_child_s) : json(nullptr)},
      {"created_at", sweep.created_at},
      {"finished_at", !live && c.last_finished_at ? json(*c.last_finished_at) : json(nullptr)},
      {"cancel_requested", sweep.cancel_requested},
      {"project", sweep.project},
      {"created_by", sweep.created_by},
      {"links",
       {{"self", self},
        {"table", self + "/table"},
        {"table_csv", self + "/table.csv"},
        {"jobs", "/v1/jobs?sweep=" + sweep.id},
        {"cancel", self + "/cancel"},
        {"retry", self + "/retry"},
        {"extend", self + "/extend"}}}};
  for (const char* key : {"mode", "axes", "collect", "base", "reuse", "max_parallel", "samples",
                          "seed", "sampling"}) {
    if (definition.contains(key)) j[key] = definition[key];
  }
  return j;
}

std::string SweepCsv(const jobs::SweepDefinition& definition,
                     const std::vector<jobs::SweepRow>& rows) {
  // Straight from the rows (no JSON document in between); every record through jobs::CsvRecord.
  return jobs::SweepTableCsv(definition, rows);
}

}  // namespace cablessail::api
