// `cablessail predict RESULT.json INPUTS.csv` (server/predict_cli.hpp). RESULT.json is a result as
// `cablessail result ID`, `cablessail run` or GET /v1/jobs/{id}/result give it; its kind is read
// from its shape (weights in the cablessail.mlp/1 format: nn_fk; chosen fits: fk_poly). INPUTS.csv
// has a header of input names and one row of numbers per pose (RFC 4180; CRLF or LF). The output
// is CSV: the predicted columns, then outside_training_range (the input columns outside the
// training data's range, joined by ';'; empty inside it; "unknown" for a model stored without
// its range). Refusals print the problem JSON on stderr (paths /inputs/rows/N count data rows
// from 0, the header not counted) and exit 2.
#include "server/predict_cli.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>

#include "jobs/core/csv.hpp"
#include "jobs/kinds/predict.hpp"

namespace cablessail::server {
namespace {

using json = nlohmann::json;

constexpr const char* kPredictUsage = "usage: cablessail predict RESULT.json INPUTS.csv\n";

std::optional<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// RFC 4180 records: fields split at commas outside quotes, "" inside quotes a quote; records end
// at LF or CRLF outside quotes; blank lines are skipped.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false, any = false;
  const auto end_record = [&] {
    if (any || !field.empty() || !record.empty()) {
      record.push_back(field);
      records.push_back(record);
    }
    record.clear();
    field.clear();
    any = false;
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      quoted = any = true;
    } else if (ch == ',') {
      record.push_back(field);
      field.clear();
      any = true;
    } else if (ch == '\n' || (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n')) {
      if (ch == '\r') ++i;
      end_record();
    } else {
      field += ch;
    }
  }
  end_record();
  return records;
}

// A cell as a JSON number when it is one (surrounding blanks allowed), else as its text, so the
// predict rules name it ("must be a finite number").
json Cell(const std::string& text) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin) return text;
  while (*end == ' ' || *end == '\t') ++end;
  if (*end != '\0' || errno == ERANGE) return text;
  return v;
}

// nn_fk or fk_poly by the result's shape, or "".
std::string KindOf(const json& result) {
  if (!result.is_object()) return "";
  if (result.contains("weights") && result["weights"].is_object() &&
      result["weights"].value("format", "") == "cablessail.mlp/1")
    return "nn_fk";
  if (result.contains("chosen") && result.contains("fits")) return "fk_poly";
  return "";
}

int Refuse(const jobs::Problem& p) {
  std::cerr << p.ToJson().dump(2) << "\n";
  return 2;
}

}  // namespace

int PredictCommand(const std::vector<std::string>& args) {
  if (args.size() != 2) {
    std::cerr << kPredictUsage;
    return 2;
  }
  const auto result_text = ReadFile(args[0]);
  const auto csv_text = ReadFile(args[1]);
  if (!result_text || !csv_text) {
    std::cerr << "cablessail predict: cannot read " << (result_text ? args[1] : args[0]) << "\n";
    return 2;
  }
  json result;
  try {
    result = json::parse(*result_text);
  } catch (const json::exception& e) {
    return Refuse(
        jobs::MakeProblem(jobs::Code::kBadRequest, args[0] + " is not valid JSON: " + e.what()));
  }
  const std::string kind = KindOf(result);
  if (kind.empty()) {
    return Refuse(jobs::MakeProblem(
        jobs::Code::kUnprocessable,
        args[0] + " is not the result of an nn_fk or fk_poly job (save one with `cablessail " +
            "result ID > RESULT.json`)",
        {{"/result", "holds neither nn_fk weights nor fk_poly chosen fits"}}));
  }
  const auto records = ParseCsv(*csv_text);
  if (records.empty()) {
    return Refuse(
        jobs::MakeProblem(jobs::Code::kUnprocessable, args[1] + " is empty",
                          {{"/inputs/columns", "the CSV needs a header of input names"}}));
  }
  json inputs = {{"columns", records.front()}, {"rows", json::array()}};
  for (size_t r = 1; r < records.size(); ++r) {
    json row = json::array();
    for (const auto& cell : records[r]) row.push_back(Cell(cell));
    inputs["rows"].push_back(std::move(row));
  }
  auto answer = jobs::PredictFromResult(kind, result, inputs);
  if (const auto* p = std::get_if<jobs::Problem>(&answer)) return Refuse(*p);
  const json& out = std::get<json>(answer);
  std::vector<json> header(out["columns"].begin(), out["columns"].end());
  header.emplace_back("outside_training_range");
  std::cout << jobs::CsvRecord(header);
  for (size_t t = 0; t < out["rows"].size(); ++t) {
    std::vector<json> fields(out["rows"][t].begin(), out["rows"][t].end());
    const json& flags = out["outside_training_range"][t];
    std::string joined = flags.is_null() ? "unknown" : "";
    for (const auto& f : flags.is_null() ? json::array() : flags) {
      if (!joined.empty()) joined += ';';
      joined += f.get<std::string>();
    }
    fields.emplace_back(joined);
    std::cout << jobs::CsvRecord(fields);
  }
  return 0;
}

}  // namespace cablessail::server
