#include "jobs/core/csv.hpp"

#include <set>

namespace cablessail::jobs {

using nlohmann::json;

bool IsScalarArray(const json& v) {
  if (!v.is_array()) return false;
  for (const auto& e : v) {
    if (e.is_structured()) return false;
  }
  return true;
}

std::string CsvField(const json& v) {
  std::string text;
  if (v.is_null()) return "";
  if (v.is_string()) {
    text = v.get<std::string>();
    if (!text.empty() && std::string("=+-@\t\r").find(text[0]) != std::string::npos) {
      text.insert(text.begin(), '\'');
    }
  } else {
    text = v.dump();
  }
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted.push_back('"');
    quoted.push_back(c);
  }
  return quoted + "\"";
}

std::string CsvRecord(const std::vector<json>& fields) {
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line.push_back(',');
    line += CsvField(fields[i]);
  }
  return line + "\r\n";
}

std::variant<std::string, CsvError> TableToCsv(const json& t) {
  std::string csv;
  if (t.is_object() && t.contains("columns") && t.contains("rows") && t["columns"].is_array() &&
      t["rows"].is_array()) {
    csv = CsvRecord(std::vector<json>(t["columns"].begin(), t["columns"].end()));
    for (const auto& row : t["rows"]) {
      if (!row.is_array()) return CsvError{"rows must be arrays"};
      csv += CsvRecord(std::vector<json>(row.begin(), row.end()));
    }
    return csv;
  }
  if (t.is_array() && !t.empty() && t[0].is_object()) {
    std::vector<std::string> columns;
    std::set<std::string> seen;
    for (const auto& row : t) {
      if (!row.is_object()) return CsvError{"every row must be an object"};
      for (auto it = row.begin(); it != row.end(); ++it) {
        if (seen.insert(it.key()).second) columns.push_back(it.key());
      }
    }
    csv = CsvRecord(std::vector<json>(columns.begin(), columns.end()));
    for (const auto& row : t) {
      std::vector<json> cells;
      for (const auto& c : columns) cells.push_back(row.value(c, json(nullptr)));
      csv += CsvRecord(cells);
    }
    return csv;
  }
  if (t.is_array() && !t.empty() && t[0].is_array()) {
    for (const auto& row : t) {
      if (!row.is_array()) return CsvError{"every row must be an array"};
      csv += CsvRecord(std::vector<json>(row.begin(), row.end()));
    }
    return csv;
  }
  if (t.is_object() && !t.empty()) {
    std::vector<json> header;
    size_t n = 0;
    for (auto it = t.begin(); it != t.end(); ++it) {
      if (!IsScalarArray(it.value()))
        return CsvError{"is an object whose members are not all arrays"};
      if (header.empty()) n = it.value().size();
      if (it.value().size() != n) return CsvError{"has columns of different lengths"};
      header.push_back(it.key());
    }
    csv = CsvRecord(header);
    for (size_t r = 0; r < n; ++r) {
      std::vector<json> cells;
      for (auto it = t.begin(); it != t.end(); ++it) cells.push_back(it.value()[r]);
      csv += CsvRecord(cells);
    }
    return csv;
  }
  if (IsScalarArray(t) && !t.empty()) {
    csv = "value\r\n";
    for (const auto& v : t) csv += CsvRecord({v});
    return csv;
  }
  return CsvError{
      "is not a table (expected {columns, rows}, an array of objects or arrays, or an object of "
      "equal-length arrays)"};
}

}  // namespace cablessail::jobs
