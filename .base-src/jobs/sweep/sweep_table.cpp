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
  std::string out;
  const auto cols = TableColumns(d);
  for (size_t i = 0; i < cols.size(); ++i) (out += i ? "," : "") += CsvField(cols[i]);
  out += "\r\n";
  for (const SweepRow& row : rows) {
    out += std::to_string(row.index);
    for (const auto& v : json::parse(row.point)) (out += ',') += CsvField(v);
    if (row.collected) {
      for (const auto& v : json::parse(*row.collected)) (out += ',') += CsvField(v);
    } else {
      out.append(d.collect.size(), ',');
    }
    out += ',' + CsvField(StateName(row.state)) + ',' + (row.reason ? CsvField(*row.reason) : "") +
           ',' + CsvField(row.job_id);
    out += "\r\n";
  }
  return out;
}

}  // namespace cablessail::jobs
