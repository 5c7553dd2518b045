// `cablessail submit|get|list|result|cancel|watch`: a thin HTTP client of API v1, like `gh` for
// this service. It prints what the server sends (JSON) and maps outcomes to `run`'s exit codes.
#include "server/client.hpp"

#include <httplib.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "jobs/core/csv.hpp"
#include "jobs/core/job_state.hpp"

namespace cablessail::server {

namespace {

using json = nlohmann::json;

constexpr int kOk = 0, kFailed = 1, kRefused = 2;

struct ClientOptions {
  std::string server = "http://127.0.0.1:8080";
  std::string token;
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;  // --name value
  std::set<std::string> flags;                // --name
};

// Flags that take no value, per command.
const std::set<std::string> kBoolFlags = {"--wait", "--csv", "--quiet"};

std::optional<ClientOptions> ParseArgs(const std::vector<std::string>& args, std::string& error) {
  ClientOptions o;
  if (const char* s = std::getenv("CABLESSAIL_SERVER"); s && *s) o.server = s;
  if (const char* t = std::getenv("CABLESSAIL_TOKEN"); t && *t) o.token = t;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0 || a == "-") {
      o.positional.push_back(a);
    } else if (kBoolFlags.count(a)) {
      o.flags.insert(a);
    } else if (i + 1 < args.size()) {
      const std::string value = args[++i];
      if (a == "--server") {
        o.server = value;
      } else if (a == "--token") {
        o.token = value;
      } else {
        o.values[a] = value;
      }
    } else {
      error = a + " needs a value";
      return std::nullopt;
    }
  }
  while (!o.server.empty() && o.server.back() == '/') o.server.pop_back();
  return o;
}

struct Reply {
  int status = 0;  // 0: no answer (connection failed)
  std::string body, error;
  httplib::Headers headers;
  std::string Header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? "" : it->second;
  }
};

class Http {
 public:
  explicit Http(const ClientOptions& o) : client_(o.server), server_(o.server) {
    client_.set_connection_timeout(5, 0);
    client_.set_read_timeout(60, 0);
    if (!o.token.empty()) headers_.emplace("Authorization", "Bearer " + o.token);
  }
  Reply Get(const std::string& path, const std::string& etag = "") {
    auto headers = headers_;
    if (!etag.empty()) headers.emplace("If-None-Match", etag);
    return Wrap(client_.Get(path, headers));
  }
  Reply Post(const std::string& path, const std::string& body, const httplib::Headers& extra = {}) {
    auto headers = headers_;
    headers.insert(extra.begin(), extra.end());
    // Without a JSON body the server's cross-site guard asks for this header (any value).
    headers.emplace("X-Requested-With", "cablessail");
    if (body.empty()) return Wrap(client_.Post(path, headers));
    return Wrap(client_.Post(path, headers, body, "application/json"));
  }
  const std::string& server() const { return server_; }

 private:
  Reply Wrap(const httplib::Result& r) {
    Reply reply;
    if (!r) {
      reply.error = "cannot reach " + server_ + ": " + httplib::to_string(r.error());
      return reply;
    }
    reply.status = r->status;
    reply.body = r->body;
    reply.headers = r->headers;
    return reply;
  }
  httplib::Client client_;
  std::string server_;
  httplib::Headers headers_;
};

// Prints a non-2xx reply and returns the exit code it stands for.
int Report(const Reply& r) {
  if (r.status == 0) {
    std::cerr << "cablessail: " << r.error << "\n";
    return kFailed;
  }
  std::cerr << r.body << (r.body.empty() || r.body.back() != '\n' ? "\n" : "");
  return r.status >= 400 && r.status < 500 ? kRefused : kFailed;
}

bool Ok(const Reply& r) { return r.status >= 200 && r.status < 300; }

void PrintJson(const std::string& body) {
  try {
    std::cout << json::parse(body).dump(2) << "\n";
  } catch (const json::exception&) {
    std::cout << body << "\n";
  }
}

std::optional<jobs::JobState> StateOf(const json& job) {
  return jobs::ParseState(job.value("state", ""));
}

std::string Text(const json& v) {
  return v.is_string() ? v.get<std::string>() : v.is_null() ? "" : v.dump();
}

// Rows and columns of a JSON table: {"columns": [..], "rows": [[..], ..]} (the kinds' tables), an
// array of objects (rows), an array of arrays, an array of scalars, or an object of equal-length
// arrays (columns).
bool ToTable(const json& value, std::vector<std::string>& columns,
             std::vector<std::vector<json>>& rows) {
  if (value.is_object() && value.contains("columns") && value.contains("rows") &&
      value["columns"].is_array() && value["rows"].is_array()) {
    for (const auto& c : value["columns"])
      columns.push_back(c.is_string() ? c.get<std::string>() : c.dump());
    for (const auto& row : value["rows"]) {
      if (!row.is_array()) return false;
      rows.emplace_back(row.begin(), row.end());
    }
    return true;
  }
  if (value.is_object()) {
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
  if (!value.is_array()) return false;
  std::set<std::string> seen;
  for (const auto& row : value) {
    if (!row.is_object()) continue;
    for (const auto& [key, _] : row.items())
      if (seen.insert(key).second) columns.push_back(key);
  }
  for (const auto& row : value) {
    std::vector<json> cells;
    if (row.is_object()) {
      for (const auto& c : columns) cells.push_back(row.contains(c) ? row[c] : json(nullptr));
    } else if (row.is_array()) {
      for (const auto& v : row) cells.push_back(v);
    } else {
      cells.push_back(row);
    }
    rows.push_back(std::move(cells));
  }
  if (columns.empty()) {
    const size_t width = rows.empty() ? 0 : rows[0].size();
    for (size_t i = 0; i < width; ++i) columns.push_back(width == 1 ? "value" : std::to_string(i));
  }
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
      std::cout << (i ? "  " : "") << line[i]
                << std::string(i + 1 < line.size() ? width[i] - line[i].size() : 0, ' ');
    }
    std::cout << "\n";
  }
}

// Shows the job's progress until it finishes; returns the last job document. Honours
// Retry-After and sends If-None-Match, so an unchanged job costs a 304.
std::optional<json> Watch(Http& http, const std::string& id, bool bar, int& code) {
  std::string etag;
  json job;
  const auto start = std::chrono::steady_clock::now();
  std::optional<std::pair<double, double>> first;  // (seconds, progress) when progress was seen
  for (;;) {
    const Reply r = http.Get("/v1/jobs/" + id, etag);
    if (r.status != 304) {
      if (!Ok(r)) {
        code = Report(r);
        return std::nullopt;
      }
      job = json::parse(r.body);
      etag = r.Header("ETag");
    }
    const std::string state_name = job.value("state", "");
    const auto state = jobs::ParseState(state_name);
    const double p = job.value("progress", 0.0);
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (state == jobs::JobState::kRunning && p > 0 && !first) first = {t, p};
    if (bar) {
      const int filled = static_cast<int>(p * 30);
      std::string eta;
      if (job.contains("eta_s") && job["eta_s"].is_number()) {  // the server's measured rate
        eta = "  ETA " + std::to_string(static_cast<long>(job["eta_s"].get<double>() + 0.5)) + " s";
      } else if (first && p > first->second && t > first->first) {
        const double rate = (p - first->second) / (t - first->first);  // measured here
        eta = "  ETA " + std::to_string(static_cast<long>((1 - p) / rate + 0.5)) + " s";
      }
      const std::string phase = job.contains("phase") && job["phase"].is_string()
                                    ? job["phase"].get<std::string>()
                                    : state_name;
      std::fprintf(stderr, "\r%-20s [%s%s] %3d%%%-14s", phase.c_str(),
                   std::string(filled, '#').c_str(), std::string(30 - filled, ' ').c_str(),
                   static_cast<int>(p * 100), eta.c_str());
    }
    if (!state || !jobs::IsLive(*state)) break;
    int wait_ms = 500;
    if (const auto ra = r.Header("Retry-After"); !ra.empty())
      wait_ms = std::atoi(ra.c_str()) * 1000;
    std::this_thread::sleep_for(std::chrono::milliseconds(std::clamp(wait_ms, 100, 10000)));
  }
  if (bar) std::fprintf(stderr, "\n");
  code = StateOf(job) == jobs::JobState::kSucceeded ? kOk : kFailed;
  return job;
}

// After a watch: the result on stdout (succeeded) or the job's problem on stderr.
int FinishedJob(Http& http, const json& job) {
  if (StateOf(job) != jobs::JobState::kSucceeded) {
    const json error = job.contains("error") && !job["error"].is_null()
                           ? job["error"]
                           : json{{"state", job.value("state", "")}};
    std::cerr << error.dump(2) << "\n";
    return kFailed;
  }
  const Reply r = http.Get("/v1/jobs/" + job.value("id", "") + "/result");
  if (!Ok(r)) return Report(r);
  PrintJson(r.body);
  return kOk;
}

int Submit(Http& http, const ClientOptions& o) {
  if (o.positional.size() != 1) {
    std::cerr << ClientUsage();
    return kRefused;
  }
  std::string text;
  if (o.positional[0] == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), {});
  } else {
    std::ifstream in(o.positional[0]);
    if (!in) {
      std::cerr << "cablessail submit: cannot read " << o.positional[0] << "\n";
      return kRefused;
    }
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  httplib::Headers extra;
  if (auto it = o.values.find("--idempotency-key"); it != o.values.end())
    extra.emplace("Idempotency-Key", it->second);
  const Reply r = http.Post("/v1/jobs", text, extra);
  if (!Ok(r)) return Report(r);
  if (!o.flags.count("--wait")) {
    PrintJson(r.body);
    return kOk;
  }
  const std::string id = json::parse(r.body).value("id", "");
  int code = kOk;
  const auto job = Watch(http, id, isatty(STDERR_FILENO) && !o.flags.count("--quiet"), code);
  return job ? FinishedJob(http, *job) : code;
}

int Result(Http& http, const ClientOptions& o) {
  const Reply r = http.Get("/v1/jobs/" + o.positional[0] + "/result");
  if (!Ok(r)) return Report(r);
  const auto table = o.values.find("--table");
  if (table == o.values.end()) {
    if (o.flags.count("--csv")) {
      std::cerr << "cablessail result: --csv needs --table POINTER\n";
      return kRefused;
    }
    PrintJson(r.body);
    return kOk;
  }
  const json result = json::parse(r.body);
  json value;
  try {
    value = result.at(json::json_pointer(table->second));
  } catch (const json::exception& e) {
    std::cerr << "cablessail result: --table " << table->second << ": " << e.what() << "\n";
    return kRefused;
  }
  std::vector<std::string> columns;
  std::vector<std::vector<json>> rows;
  if (!ToTable(value, columns, rows)) {
    std::cerr << "cablessail result: " << table->second
              << " is not a table (an array, or an object of equal-length arrays)\n";
    return kRefused;
  }
  PrintTable(columns, rows, o.flags.count("--csv") > 0);
  return kOk;
}

int List(Http& http, const ClientOptions& o) {
  httplib::Params params;
  for (const char* name : {"state", "kind", "tag", "limit", "cursor"}) {
    if (auto it = o.values.find(std::string("--") + name); it != o.values.end())
      params.emplace(name, it->second);
  }
  const std::string query = httplib::detail::params_to_query_str(params);
  const Reply r = http.Get("/v1/jobs" + (query.empty() ? "" : "?" + query));
  if (!Ok(r)) return Report(r);
  PrintJson(r.body);
  return kOk;
}

}  // namespace

std::string ClientUsage() {
  return "usage: cablessail submit FILE|- [--wait] [--quiet] [--idempotency-key KEY]\n"
         "       cablessail get ID\n"
         "       cablessail list [--state S] [--kind K] [--tag T] [--limit N] [--cursor C]\n"
         "       cablessail result ID [--table JSON_POINTER [--csv]]\n"
         "       cablessail cancel ID\n"
         "       cablessail watch ID\n"
         "  every command takes --server URL (env CABLESSAIL_SERVER, default "
         "http://127.0.0.1:8080)\n"
         "  and --token TOKEN (env CABLESSAIL_TOKEN, sent as Authorization: Bearer)\n"
         "  exit codes: 0 done, 1 the job or the server failed, 2 the request was refused\n";
}

bool IsClientCommand(const std::string& c) {
  return c == "submit" || c == "get" || c == "list" || c == "result" || c == "cancel" ||
         c == "watch";
}

int RunClient(const std::string& command, const std::vector<std::string>& args) {
  std::string error;
  const auto parsed = ParseArgs(args, error);
  const bool needs_id = command != "submit" && command != "list";
  if (!parsed || (needs_id && parsed->positional.size() != 1) ||
      (command == "list" && !parsed->positional.empty())) {
    std::cerr << (error.empty() ? "" : "cablessail " + command + ": " + error + "\n")
              << ClientUsage();
    return kRefused;
  }
  const ClientOptions& o = *parsed;
  Http http(o);
  if (command == "submit") return Submit(http, o);
  if (command == "list") return List(http, o);
  if (command == "result") return Result(http, o);
  const std::string& id = o.positional[0];
  if (command == "cancel") {
    const Reply r = http.Post("/v1/jobs/" + id + "/cancel", "");
    if (!Ok(r)) return Report(r);
    PrintJson(r.body);
    return kOk;
  }
  if (command == "get") {
    const Reply r = http.Get("/v1/jobs/" + id);
    if (!Ok(r)) return Report(r);
    PrintJson(r.body);
    return kOk;
  }
  int code = kOk;  // watch: the finished job on stdout, its outcome in the exit code
  const auto job = Watch(http, id, isatty(STDERR_FILENO) != 0, code);
  if (job) PrintJson(job->dump());
  return code;
}

}  // namespace cablessail::server
