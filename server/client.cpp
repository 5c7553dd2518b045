// `cablessail submit|get|list|result|cancel|watch`: a thin HTTP client of API v1, like `gh` for
// this service. It prints what the server sends (JSON; `list` and `get` as tables unless --json),
// verifies TLS servers against the system's CAs or --cacert, retries 429/503 after Retry-After,
// and maps outcomes to `run`'s exit codes.
#include "server/client.hpp"

#include <httplib.h>
#include <unistd.h>

#include <algorithm>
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

#include "jobs/core/job_state.hpp"
#include "server/client_output.hpp"

namespace cablessail::server {

namespace {

using json = nlohmann::json;

constexpr int kOk = 0, kFailed = 1, kRefused = 2;
// 429 and 503 mean "nothing was done, come back after Retry-After" (the server stores nothing on
// either), so every request is sent again, at most kRetries times, each after its Retry-After
// (1 s when absent); a Retry-After over kMaxRetryWaitS is not waited for.
constexpr int kRetries = 3;
constexpr int kMaxRetryWaitS = 60;

struct ClientOptions {
  std::string server = "http://127.0.0.1:8080";
  std::string token;
  std::string cacert;  // PEM file of the CA (or the self-signed certificate) to trust
  std::vector<std::string> positional;
  std::multimap<std::string, std::string> values;  // --name value (repeatable ones: all kept)
  std::set<std::string> flags;                     // --name
};

// Flags that take no value, per command.
const std::set<std::string> kBoolFlags = {"--wait", "--csv", "--quiet", "--json"};

std::optional<ClientOptions> ParseArgs(const std::vector<std::string>& args, std::string& error) {
  ClientOptions o;
  if (const char* s = std::getenv("CABLESSAIL_SERVER"); s && *s) o.server = s;
  if (const char* t = std::getenv("CABLESSAIL_TOKEN"); t && *t) o.token = t;
  if (const char* c = std::getenv("CABLESSAIL_CACERT"); c && *c) o.cacert = c;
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
      } else if (a == "--cacert") {
        o.cacert = value;
      } else {
        o.values.emplace(a, value);
      }
    } else {
      error = a + " needs a value";
      return std::nullopt;
    }
  }
  while (!o.server.empty() && o.server.back() == '/') o.server.pop_back();
  if (!o.cacert.empty() && !std::ifstream(o.cacert)) {
    error = "cannot read the CA certificate " + o.cacert + " (--cacert or CABLESSAIL_CACERT)";
    return std::nullopt;
  }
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

// Seconds of a Retry-After given in seconds (1 when absent); nullopt for an HTTP date or junk.
std::optional<int> RetryAfterS(const std::string& value) {
  if (value.empty()) return 1;
  if (value.size() > 9 || value.find_first_not_of("0123456789") != std::string::npos)
    return std::nullopt;
  return std::atoi(value.c_str());
}

class Http {
 public:
  explicit Http(const ClientOptions& o) : client_(o.server), server_(o.server) {
    client_.set_connection_timeout(5, 0);
    client_.set_read_timeout(60, 0);
    // https: verified against the system's CAs, or only against --cacert when given.
    if (!o.cacert.empty()) client_.set_ca_cert_path(o.cacert.c_str());
    if (!o.token.empty()) headers_.emplace("Authorization", "Bearer " + o.token);
  }
  Reply Get(const std::string& path, const std::string& etag = "") {
    auto headers = headers_;
    if (!etag.empty()) headers.emplace("If-None-Match", etag);
    return Retrying([&] { return client_.Get(path, headers); });
  }
  Reply Post(const std::string& path, const std::string& body, const httplib::Headers& extra = {}) {
    auto headers = headers_;
    headers.insert(extra.begin(), extra.end());
    // Without a JSON body the server's cross-site guard asks for this header (any value).
    headers.emplace("X-Requested-With", "cablessail");
    return Retrying([&] {
      return body.empty() ? client_.Post(path, headers)
                          : client_.Post(path, headers, body, "application/json");
    });
  }
  const std::string& server() const { return server_; }

 private:
  template <typename Send>
  Reply Retrying(const Send& send) {
    for (int attempt = 0;; ++attempt) {
      Reply r = Wrap(send());
      if ((r.status != 429 && r.status != 503) || attempt == kRetries) return r;
      const auto wait_s = RetryAfterS(r.Header("Retry-After"));
      if (!wait_s || *wait_s > kMaxRetryWaitS) return r;
      std::cerr << "cablessail: " << r.status << " from the server, retry " << attempt + 1 << " of "
                << kRetries << " in " << *wait_s << " s (Retry-After)\n";
      std::this_thread::sleep_for(std::chrono::seconds(*wait_s));
    }
  }
  Reply Wrap(const httplib::Result& r) {
    Reply reply;
    if (!r) {
      reply.error = "cannot reach " + server_ + ": " + httplib::to_string(r.error());
      if (r.error() == httplib::Error::SSLServerVerification)
        reply.error +=
            " (the server's certificate is not signed by a CA this machine trusts: "
            "pass the CA's or the server's certificate with --cacert FILE or "
            "CABLESSAIL_CACERT)";
      if (r.error() == httplib::Error::SSLLoadingCerts)
        reply.error += " (the --cacert file is not a PEM certificate)";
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

std::optional<jobs::JobState> StateOf(const json& job) {
  return jobs::ParseState(job.value("state", ""));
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
  const auto table = o.values.find("--table");  // the first, if given twice
  if (table == o.values.end()) {
    if (o.flags.count("--csv")) {
      std::cerr << "cablessail result: --csv needs --table POINTER\n";
      return kRefused;
    }
    PrintJson(r.body);
    return kOk;
  }
  const json result = json::parse(r.body);
  json value, parent;
  try {
    const json::json_pointer pointer(table->second);
    value = result.at(pointer);
    if (!pointer.empty()) parent = result.at(pointer.parent_pointer());
  } catch (const json::exception& e) {
    std::cerr << "cablessail result: --table " << table->second << ": " << e.what() << "\n";
    return kRefused;
  }
  std::vector<std::string> columns;
  std::vector<std::vector<json>> rows;
  if (!ToTable(value, table->second, parent, columns, rows)) {
    std::cerr << "cablessail result: " << table->second
              << " is not a table (an array, or an object of equal-length arrays)\n";
    return kRefused;
  }
  PrintTable(columns, rows, o.flags.count("--csv") > 0);
  return kOk;
}

// The filters of GET /v1/jobs, as --flags (created_by as --created-by); tag and where repeat.
const char* const kListFilters[] = {
    "state",          "kind",           "tag",    "name",          "created_by",
    "project",        "spec_hash",      "sweep",  "where",         "order_by",
    "view",           "limit",          "cursor", "created_after", "created_before",
    "finished_after", "finished_before"};

int List(Http& http, const ClientOptions& o) {
  httplib::Params params;
  for (const char* name : kListFilters) {
    std::string flag = std::string("--") + name;
    std::replace(flag.begin() + 2, flag.end(), '_', '-');
    const auto [first, last] = o.values.equal_range(flag);
    for (auto it = first; it != last; ++it) params.emplace(name, it->second);
  }
  const std::string query = httplib::detail::params_to_query_str(params);
  const Reply r = http.Get("/v1/jobs" + (query.empty() ? "" : "?" + query));
  if (!Ok(r)) return Report(r);
  if (o.flags.count("--json")) {
    PrintJson(r.body);
  } else {
    PrintJobList(json::parse(r.body));
  }
  return kOk;
}

}  // namespace

std::string ClientUsage() {
  return "usage: cablessail submit FILE|- [--wait] [--quiet] [--idempotency-key KEY]\n"
         "       cablessail get ID [--json]\n"
         "       cablessail list [--json] [--state S] [--kind K] [--tag T]... [--name SUBSTRING]\n"
         "                       [--created-by U] [--project P] [--spec-hash H] [--sweep ID]\n"
         "                       [--where 'POINTER OP VALUE']... [--order-by KEY] [--view V]\n"
         "                       [--created-after T] [--created-before T] [--finished-after T]\n"
         "                       [--finished-before T] [--limit N] [--cursor C]\n"
         "       cablessail result ID [--table JSON_POINTER [--csv]]\n"
         "       cablessail cancel ID\n"
         "       cablessail watch ID\n"
         "  get and list print tables; --json prints the server's JSON instead\n"
         "  every command takes --server URL (env CABLESSAIL_SERVER, default "
         "http://127.0.0.1:8080),\n"
         "  --token TOKEN (env CABLESSAIL_TOKEN, sent as Authorization: Bearer) and, for https,\n"
         "  --cacert FILE (env CABLESSAIL_CACERT): the PEM certificate of the CA to trust, e.g. a\n"
         "  team server's self-signed cert.pem (else the system's CAs)\n"
         "  429 and 503 answers are retried up to " +
         std::to_string(kRetries) + " times after their Retry-After (a wait over " +
         std::to_string(kMaxRetryWaitS) +
         " s is not taken)\n"
         "  exit codes: 0 done, 1 the job or the server failed, 2 the request was refused\n";
}

bool IsClientCommand(const std::string& c) {
  return c == "submit" || c == "get" || c == "list" || c == "result" || c == "cancel" ||
         c == "watch";
}

int RunClient(const std::string& command, const std::vector<std::string>& args) {
  if (std::find_if(args.begin(), args.end(),
                   [](const std::string& a) { return a == "--help" || a == "-h"; }) != args.end()) {
    std::cout << ClientUsage();
    return kOk;
  }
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
    if (o.flags.count("--json")) {
      PrintJson(r.body);
    } else {
      PrintJob(json::parse(r.body));
    }
    return kOk;
  }
  int code = kOk;  // watch: the finished job on stdout, its outcome in the exit code
  const auto job = Watch(http, id, isatty(STDERR_FILENO) != 0, code);
  if (job) PrintJson(job->dump());
  return code;
}

}  // namespace cablessail::server
