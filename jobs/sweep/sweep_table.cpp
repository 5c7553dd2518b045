// A sweep's table: each child's collected columns, as JSON and as CSV.
#include <string>
#include <string_view>
#include <vector>

#include "jobs/core/csv.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {

json CollectValues(const json& result,
                   const std::vector<std::pair<std::string, std::string>>& cols) {
  json out = json::array();
  for (const auto& [name, pointer] : cols) {
    const json::json_pointer p(pointer);
    out.push_back(result.contains(p) ? result.at(p) : json(nullptr));
  }
  return out;
}

namespace {

std::vector<std::string> TableColumns(const SweepDefinition& d) {
  std::vector<std::string> cols = {"index"};
  for (const auto& a : d.axes) cols.push_back(a.path);
  for (const auto& c : d.collect) cols.push_back(c.first);
  for (const char* c : {"state", "reason", "job_id"}) cols.emplace_back(c);
  return cols;
}

// "[a,b]" → "a,b" (JSON array text as stored).
std::string_view Inner(const std::string& array_text) {
  if (array_text.size() < 2) return {};
  return std::string_view(array_text).substr(1, array_text.size() - 2);
}

}  // namespace

std::string SweepTableJson(const SweepDefinition& d, const std::vector<SweepRow>& rows) {
  std::string out = "{\"columns\":" + json(TableColumns(d)).dump() + ",\"rows\":[";
  std::string nulls;
  for (size_t i = 0; i < d.collect.size(); ++i) nulls += i ? ",null" : "null";
  for (size_t r = 0; r < rows.size(); ++r) {
    const SweepRow& row = rows[r];
    if (r > 0) out += ',';
    out += '[' + std::to_string(row.index);
    if (!d.axes.empty()) (out += ',') += Inner(row.point);
    if (!d.collect.empty()) {
      out += ',';
      if (row.collected) {
        out += Inner(*row.collected);
      } else {
        out += nulls;
      }
    }
    out += ',' + json(row.state).dump() + ',' + (row.reason ? json(*row.reason).dump() : "null") +
           ',' + json(row.job_id).dump() + ']';
  }
  return out + "]}";
}

std::string SweepTableCsv(const SweepDefinition& d, const std::vector<SweepRow>& rows) {
  // Every record through the one CSV writer (jobs/core/csv.hpp: quoting, CRLF).
  const auto cols = TableColumns(d);
  std::string out = CsvRecord(std::vector<json>(cols.begin(), cols.end()));
  std::vector<json> fields;
  for (const SweepRow& row : rows) {
    fields.clear();
    fields.push_back(row.index);
    for (auto& v : json::parse(row.point)) fields.push_back(std::move(v));
    if (row.collected) {
      for (auto& v : json::parse(*row.collected)) fields.push_back(std::move(v));
    } else {
      fields.resize(fields.size() + d.collect.size());  // null: the empty field
    }
    fields.push_back(std::string(StateName(row.state)));
    fields.push_back(row.reason ? json(*row.reason) : json(nullptr));
    fields.push_back(row.job_id);
    out += CsvRecord(fields);
  }
  return out;
}

}  // namespace cablessail::jobs
