// What the command-line client prints: JSON as the server sent it (indented), a table of a
// result's part (text or CSV), and jobs as readable tables (`list`, `get`; `--json` for JSON).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace cablessail::server {

// The server's body indented, or as sent when it is not JSON.
void PrintJson(const std::string& body);

// Rows and columns of a JSON table: {"columns": [..], "rows": [[..], ..]} (the kinds' tables), an
// array of objects (rows), an array of arrays, an array of scalars, or an object of equal-length
// arrays (columns). `pointer` is where the value sits in the result: an array of arrays at
// `.../rows` takes its columns from the sibling `.../columns`, else its columns are named after
// the array (`backbone_m[0]`, `backbone_m[1]`, ...), and an array of scalars has one column named
// after it. `parent` is the value one level up (null when there is none).
bool ToTable(const nlohmann::json& value, const std::string& pointer, const nlohmann::json& parent,
             std::vector<std::string>& columns, std::vector<std::vector<nlohmann::json>>& rows);

// Aligned text columns, or CSV through the server's writer (RFC 4180, CRLF).
void PrintTable(const std::vector<std::string>& columns,
                const std::vector<std::vector<nlohmann::json>>& rows, bool csv);

// `list`: one line per job (id, kind, state, progress, created, name, tags).
void PrintJobList(const nlohmann::json& page);
// `get`: one field per line, the spec and result left to --json and `result`.
void PrintJob(const nlohmann::json& job);

}  // namespace cablessail::server
