// The project's one CSV writer (RFC 4180): records end in CRLF; a field holding a comma, a quote,
// CR or LF is quoted, its quotes doubled. null is the empty field, a string is its text, any other
// JSON value its JSON text. A string a spreadsheet would run as a formula (first character
// = + - @ tab or CR) is prefixed with ' (CSV injection). The server's CSV answers, the sweep
// tables, `cablessail result --csv` and `cablessail run --csv` all write through it.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

namespace cablessail::jobs {

// The media type every CSV answer carries.
inline constexpr const char* kCsvMediaType = "text/csv; charset=utf-8";

std::string CsvField(const nlohmann::json& value);

// An array none of whose elements is an array or object: one CSV column, or one leaf of a
// compared spec (jobs/results/compare.cpp).
bool IsScalarArray(const nlohmann::json& value);
// The fields joined by commas, with the closing CRLF.
std::string CsvRecord(const std::vector<nlohmann::json>& fields);

// A table as CSV. Accepts {columns, rows}, an array of objects, an object of equal-length
// arrays, or an array of arrays. A CsvError says why the value is not a table.
struct CsvError {
  std::string message;
};
std::variant<std::string, CsvError> TableToCsv(const nlohmann::json& table);

}  // namespace cablessail::jobs
