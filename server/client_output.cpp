// The command-line client's output: indented JSON, result tables as text or CSV, job tables.
#include "server/client_output.hpp"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <set>

#include "jobs/core/csv.hpp"

namespace cablessail::server {

namespace {

using json = nlohmann::json;

std::string Text(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump();
}

// The last token of a JSON pointer, unescaped (RFC 6901), or "" for the whole document.
std::string LastToken(const std::string& pointer) {
  const size_t slash = pointer.rfind('/');
  if (slash == std::string::npos) return "";
  std::string token;
  const std::string raw = pointer.substr(slash + 1);
  for (size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] == '~' && i + 1 < raw.size()) {
      token.push_back(raw[++i] == '1' ? '/' : '~');
    } else {
      token.push_back(raw[i]);
    }
  }
  return token;
}

bool ColumnsAndRows(const json& value, std::vector<std::string>& columns,
                    std::vector<std::vector<json>>& rows) {
  for (const auto& c : value["columns"]) columns.push_back(Text(c));
  for (const auto& row : value["rows"]) {
    if (!row.is_array()) return false;
    rows.emplace_back(row.begin(), row.end());
  }
  return true;
}

bool ObjectOfColumns(const json& value, std::vector<std::string>& columns,
                     std::vector<std::vector<json>>& rows) {
  size_t n = 0;
  for (const auto& [key, col] : value.items()) {
    if (!col.is_array() || (!columns.empty() && col.size() != n)) return false;
    n = col.size();
    columns.push_back(key);
  }
  rows.assign(n, {});
  for (size_t i = 0; i < n; ++i)
    for (const auto& c : columns) rows[i].push_back(value[c][i]);
  return !columns.empty();
}

// Names for the columns of an array of arrays (or of scalars) that carries none itself.
std::vector<std::string> NamedColumns(size_t width, const std::string& pointer,
                                      const json& parent) {
  const std::string name = LastToken(pointer);
  if (name == "rows" && parent.is_object() && parent.contains("columns") &&
      parent["columns"].is_array() && parent["columns"].size() == width) {
    std::vector<std::string> columns;
    for (const auto& c : parent["columns"]) columns.push_back(Text(c));
    return columns;
  }
  std::vector<std::string> columns;
  const std::string base = name.empty() ? "value" : name;
  for (size_t i = 0; i < width; ++i)
    columns.push_back(width == 1 ? base : base + "[" + std::to_string(i) + "]");
  return columns;
}

}  // namespace

void PrintJson(const std::string& body) {
  try {
    std::cout << json::parse(body).dump(2) << "\n";
  } catch (const json::exception&) {
    std::cout << body << "\n";
  }
}

bool ToTable(const json& value, const std::string& pointer, const json& parent,
             std::vector<std::string>& columns, std::vector<std::vector<json>>& rows) {
  if (value.is_object() && value.contains("columns") && value.contains("rows") &&
      value["columns"].is_array() && value["rows"].is_array())
    return ColumnsAndRows(value, columns, rows);
  if (value.is_object()) return ObjectOfColumns(value, columns, rows);
  if (!value.is_array()) return false;
  std::set<std::string> seen;
  for (const auto& row : value) {
    if (!row.is_object()) continue;
    for (const auto& [key, _] : row.items())
      if (seen.insert(key).second) columns.push_back(key);
  }
  size_t width = 0;
  for (const auto& row : value) {
    std::vector<json> cells;
    if (row.is_object()) {
      for (const auto& c : columns) cells.push_back(row.contains(c) ? row[c] : json(nullptr));
    } else if (row.is_array()) {
      cells.assign(row.begin(), row.end());
    } else {
      cells.push_back(row);
    }
    width = std::max(width, cells.size());
    rows.push_back(std::move(cells));
  }
  if (columns.empty()) columns = NamedColumns(width, pointer, parent);
  return true;
}

void PrintTable(const std::vector<std::string>& columns, const std::vector<std::vector<json>>& rows,
                bool csv) {
  if (csv) {  // the server's CSV writer: RFC 4180, CRLF
    std::cout << jobs::CsvRecord(std::vector<json>(columns.begin(), columns.end()));
    for (const auto& row : rows) std::cout << jobs::CsvRecord(row);
    return;
  }
  std::vector<std::vector<std::string>> text;
  text.push_back(columns);
  for (const auto& row : rows) {
    std::vector<std::string> line;
    for (const auto& v : row) line.push_back(Text(v));
    text.push_back(std::move(line));
  }
  std::vector<size_t> width(columns.size(), 0);
  for (const auto& line : text)
    for (size_t i = 0; i < line.size() && i < width.size(); ++i)
      width[i] = std::max(width[i], line[i].size());
  for (const auto& line : text) {
    for (size_t i = 0; i < line.size(); ++i) {
      const size_t pad = i + 1 < line.size() && i < width.size() ? width[i] - line[i].size() : 0;
      std::cout << (i ? "  " : "") << line[i] << std::string(pad, ' ');
    }
    std::cout << "\n";
  }
}

namespace {

// "2026-12-21T02:48:32.549Z" → "2026-12-21T02:48:32Z": a second is enough to read a list by.
std::string Time(const json& v) {
  const std::string t = Text(v);
  return t.size() > 19 ? t.substr(0, 19) + "Z" : t;
}

std::string Percent(const json& v) {
  return v.is_number() ? std::to_string(static_cast<int>(v.get<double>() * 100 + 0.5)) + "%" : "";
}

std::string Tags(const json& tags) {
  std::string out;
  if (!tags.is_array()) return out;
  for (const auto& t : tags) {  // appended: GCC 12 warns falsely (-Wrestrict) on "," + text
    if (!out.empty()) out += ',';
    out += Text(t);
  }
  return out;
}

std::string Field(const json& job, const char* name) {
  return job.contains(name) ? Text(job[name]) : "";
}

}  // namespace

void PrintJobList(const json& page) {
  std::vector<std::vector<json>> rows;
  for (const auto& job : page.value("items", json::array())) {
    rows.push_back({Field(job, "id"), Field(job, "kind"), Field(job, "state"),
                    Percent(job.value("progress", json())), Time(job.value("created_at", json())),
                    Field(job, "name"), Tags(job.value("tags", json()))});
  }
  PrintTable({"ID", "KIND", "STATE", "PROGRESS", "CREATED", "NAME", "TAGS"}, rows, false);
  if (page.contains("next_cursor") && page["next_cursor"].is_string())
    std::cerr << "more: --cursor " << page["next_cursor"].get<std::string>() << "\n";
}

void PrintJob(const json& job) {
  std::vector<std::vector<json>> rows;
  const auto add = [&rows](const char* label, const std::string& value) {
    if (!value.empty()) rows.push_back({std::string(label) + ":", value});
  };
  add("id", Field(job, "id"));
  add("kind", Field(job, "kind"));
  add("name", Field(job, "name"));
  add("state", Field(job, "state"));
  add("progress", Percent(job.value("progress", json())));
  add("phase", Field(job, "phase"));
  if (job.contains("eta_s") && job["eta_s"].is_number())
    add("eta", std::to_string(static_cast<long>(job["eta_s"].get<double>() + 0.5)) + " s");
  add("tags", Tags(job.value("tags", json())));
  add("note", Field(job, "note"));
  add("created_by", Field(job, "created_by"));
  add("project", Field(job, "project"));
  add("created_at", Field(job, "created_at"));
  add("started_at", Field(job, "started_at"));
  add("finished_at", Field(job, "finished_at"));
  add("attempt", Field(job, "attempt"));
  add("sweep", Field(job, "sweep_id"));
  add("reused_from", Field(job, "reused_from"));
  add("spec_hash", Field(job, "spec_hash"));
  add("engine", Field(job, "engine_version"));
  if (job.contains("error") && job["error"].is_object()) {
    const json& e = job["error"];
    add("error", e.value("reason", std::string()) + ": " + e.value("detail", std::string()));
  }
  for (const auto& row : rows) {
    const std::string label = row[0].get<std::string>();
    std::cout << label << std::string(label.size() < 13 ? 13 - label.size() : 1, ' ')
              << row[1].get<std::string>() << "\n";
  }
}

}  // namespace cablessail::server
