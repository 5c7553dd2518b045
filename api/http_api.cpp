#include "api/http_api.hpp"

#include <httplib.h>

#include <chrono>
#include <functional>
#include <set>
#include <vector>

#include "api/sweep_json.hpp"
#include "jobs/canonical.hpp"
#include "jobs/presets.hpp"

namespace cablessail::api {

using jobs::Code;
using jobs::json;
using jobs::MakeProblem;
using jobs::Problem;

namespace {

constexpr const char* kJson = "application/json";
constexpr const char* kProblemJson = "application/problem+json";

void SendProblem(httplib::Response& res, const Problem& p) {
  res.status = jobs::HttpStatus(p.code);
  res.set_content(p.ToJson().dump(), kProblemJson);
}

void SendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), kJson);
}

// Cursor: base64url of "s<seq>", opaque to clients.
constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";

std::string Base64UrlEncode(const std::string& in) {
  std::string out;
  int val = 0, bits = -6;
  for (unsigned char c : in) {
    val = (val << 8) + c;
    bits += 8;
    while (bits >= 0) {
      out.push_back(kB64[(val >> bits) & 0x3F]);
      bits -= 6;
    }
  }
  if (bits > -6) out.push_back(kB64[((val << 8) >> (bits + 8)) & 0x3F]);
  return out;
}

std::optional<std::string> Base64UrlDecode(const std::string& in) {
  std::string out;
  int val = 0, bits = -8;
  for (char c : in) {
    const char* p = std::strchr(kB64, c);
    if (p == nullptr || c == '\0') return std::nullopt;
    val = (val << 6) + static_cast<int>(p - kB64);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return out;
}

std::optional<std::int64_t> DecodeCursor(const std::string& cursor) {
  const auto text = Base64UrlDecode(cursor);
  if (!text || text->size() < 2 || (*text)[0] != 's') return std::nullopt;
  std::int64_t seq = 0;
  for (size_t i = 1; i < text->size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>((*text)[i])) || i > 18) return std::nullopt;
    seq = seq * 10 + ((*text)[i] - '0');
  }
  return seq;
}

bool IsJsonMediaType(const std::string& content_type) {
  const std::string type = content_type.substr(0, content_type.find(';'));
  std::string lower;
  for (char c : type) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      lower.push_back(static_cast<char>(std::tolower(c)));
  }
  return lower == "application/json" || (lower.rfind("application/", 0) == 0 && lower.size() > 5 &&
                                         lower.compare(lower.size() - 5, 5, "+json") == 0);
}

bool IsLive(const std::string& state) { return state == "queued" || state == "running"; }

}  // namespace

struct HttpApi::Impl {
  // Path parameters in route order ({id}, {kind}).
  using Params = std::vector<std::string>;
  using Handler = std::function<void(const httplib::Request&, httplib::Response&, const Params&)>;
  struct Route {
    std::string method, name;
    std::vector<std::string> segments;  // "{...}" matches one segment of [A-Za-z0-9_-]{1,64}
    Handler handler;
  };

  static std::vector<std::string> Split(const std::string& path) {
    std::vector<std::string> out;
    size_t start = 1;
    while (start <= path.size()) {
      const size_t slash = path.find('/', start);
      const size_t end = slash == std::string::npos ? path.size() : slash;
      out.push_back(path.substr(start, end - start));
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
    return out;
  }

  static bool Match(const Route& route, const std::vector<std::string>& segments, Params& params) {
    if (segments.size() != route.segments.size()) return false;
    params.clear();
    for (size_t i = 0; i < segments.size(); ++i) {
      const auto& want = route.segments[i];
      if (!want.empty() && want.front() == '{') {
        const auto& got = segments[i];
        if (got.empty() || got.size() > 64) return false;
        for (char c : got) {
          if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
        }
        params.push_back(got);
      } else if (want != segments[i]) {
        return false;
      }
    }
    return true;
  }

  jobs::JobService& service;
  ApiOptions options;
  httplib::Server server;
  std::vector<Route> routes;
  json openapi;

  Impl(jobs::JobService& s, ApiOptions o) : service(s), options(o) {
    openapi = BuildOpenApi(service.kinds());
    AddRoutes();
    server.new_task_queue = [n = options.http_threads] { return new httplib::ThreadPool(n); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_keep_alive_max_count(100000);
    server.set_keep_alive_timeout(5);
    server.set_tcp_nodelay(true);
    const auto dispatch = [this](const httplib::Request& req, httplib::Response& res) {
      Dispatch(req, res);
    };
    // RFC 9112 §6.3: a request with neither Content-Length nor Transfer-Encoding has an empty
    // body. httplib 0.11 instead reads such a POST until the connection's read timeout (5 s) and
    // answers 400, so `curl -X POST .../cancel` hung. The pre-routing hook runs before httplib
    // reads any body, so bodiless requests are dispatched here with an empty body.
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (req.has_header("Content-Length") || req.has_header("Transfer-Encoding"))
        return httplib::Server::HandlerResponse::Unhandled;
      Dispatch(req, res);
      return httplib::Server::HandlerResponse::Handled;
    });
    for (const char* pattern : {".*"}) {
      server.Get(pattern, dispatch);
      server.Post(pattern, dispatch);
      server.Put(pattern, dispatch);
      server.Patch(pattern, dispatch);
      server.Delete(pattern, dispatch);
      server.Options(pattern, dispatch);
    }
    // httplib's own errors (413, 400 on a broken request line) become problems too.
    server.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          Code code = Code::kInternal;
          std::string detail = "the server could not handle the request";
          if (res.status == 413) {
            code = Code::kPayloadTooLarge;
            detail = "the request body exceeds the limit of " +
                     std::to_string(options.max_body_bytes) + " bytes";
          } else if (res.status == 400) {
            code = Code::kBadRequest;
            detail = "the HTTP request is malformed";
          } else if (res.status == 404) {
            code = Code::kNotFound;
            detail = "no route " + req.path;
          }
          const int status = res.status;
          SendProblem(res, MakeProblem(code, detail));
          res.status = status;
          service.metrics().ObserveRequest("other", req.method, status);
          return httplib::Server::HandlerResponse::Handled;
        }));
    server.set_exception_handler(
        [](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
          std::string what = "unknown error";
          try {
            std::rethrow_exception(ep);
          } catch (const std::exception& e) {
            what = e.what();
          } catch (...) {
          }
          SendProblem(res, MakeProblem(Code::kInternal, "internal error: " + what));
        });
  }

  void Add(std::string method, std::string name, Handler handler) {
    auto segments = Split(name);
    routes.push_back({std::move(method), std::move(name), std::move(segments), std::move(handler)});
  }

  void Dispatch(const httplib::Request& req, httplib::Response& res) {
    const auto start = std::chrono::steady_clock::now();
    const auto elapsed = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    std::set<std::string> allowed;
    std::string route_name = "unmatched";
    try {
      const auto segments = Split(req.path);
      Params match;
      for (const auto& route : routes) {
        if (req.path.empty() || req.path[0] != '/' || !Match(route, segments, match)) continue;
        // HEAD is GET without the body (httplib drops it when writing the response).
        const bool same =
            route.method == req.method || (req.method == "HEAD" && route.method == "GET");
        if (!same) {
          allowed.insert(route.method);
          if (route.method == "GET") allowed.insert("HEAD");
          continue;
        }
        route_name = route.name;
        route.handler(req, res, match);
        service.metrics().ObserveRequest(route_name, req.method, res.status, elapsed());
        return;
      }
      if (!allowed.empty()) {
        std::string allow;
        for (const auto& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
        res.set_header("Allow", allow);
        SendProblem(res,
                    MakeProblem(Code::kMethodNotAllowed, req.method + " is not allowed on " +
                                                             req.path + "; allowed: " + allow));
      } else {
        SendProblem(res, MakeProblem(Code::kNotFound, "no route " + req.path));
      }
    } catch (const std::exception& e) {
      SendProblem(res, MakeProblem(Code::kInternal, std::string("internal error: ") + e.what()));
    }
    service.metrics().ObserveRequest(route_name, req.method, res.status, elapsed());
  }

  // Reads a JSON body, answering 415/400 itself; nullopt when it did.
  std::optional<json> ReadJsonBody(const httplib::Request& req, httplib::Response& res) {
    if (!IsJsonMediaType(req.get_header_value("Content-Type"))) {
      SendProblem(res, MakeProblem(Code::kUnsupportedMediaType,
                                   "send the body as JSON with Content-Type: application/json "
                                   "(got '" +
                                       req.get_header_value("Content-Type") + "')"));
      return std::nullopt;
    }
    try {
      return json::parse(req.body);
    } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
      SendProblem(res, MakeProblem(Code::kBadRequest,
                                   std::string("the body is not valid JSON: ") + e.what()));
      return std::nullopt;
    }
  }

  void SendJob(httplib::Response& res, int status, const jobs::JobRecord& job) {
    res.set_header("ETag", "\"" + job.id + "." + std::to_string(job.version) + "\"");
    if (IsLive(job.state)) res.set_header("Retry-After", "1");
    res.status = status;
    res.set_content(jobs::JobJsonText(job), kJson);
  }

  void NotFoundJob(httplib::Response& res, const std::string& id) {
    SendProblem(res, MakeProblem(Code::kNotFound, "no job " + id));
  }

  void AddRoutes() {
    Add("POST", "/v1/jobs", [this](auto& req, auto& res, auto&) {
      auto body = ReadJsonBody(req, res);
      if (!body) return;
      std::optional<std::string> key;
      if (!ReadIdempotencyKey(req, res, key)) return;
      auto outcome = service.Submit(*body, key);
      if (auto* problem = std::get_if<Problem>(&outcome)) {
        SendProblem(res, *problem);
        return;
      }
      const auto& submitted = std::get<jobs::SubmitResult>(outcome);
      res.set_header("Location", "/v1/jobs/" + submitted.job.id);
      SendJob(res, submitted.created ? 202 : 200, submitted.job);
    });
    Add("GET", "/v1/jobs", [this](auto& req, auto& res, auto&) { ListJobs(req, res); });
    Add("GET", "/v1/jobs/{id}", [this](auto& req, auto& res, auto& m) {
      const auto job = service.Get(m[0]);
      if (!job) return NotFoundJob(res, m[0]);
      const std::string etag = "\"" + job->id + "." + std::to_string(job->version) + "\"";
      if (req.get_header_value("If-None-Match") == etag) {
        res.status = 304;
        res.set_header("ETag", etag);
        if (IsLive(job->state)) res.set_header("Retry-After", "1");
        return;
      }
      SendJob(res, 200, *job);
    });
    Add("GET", "/v1/jobs/{id}/result", [this](auto& req, auto& res, auto& m) {
      const auto job = service.Get(m[0]);
      if (!job) return NotFoundJob(res, m[0]);
      if (job->state != "succeeded") {
        Problem p = MakeProblem(Code::kConflict, "job " + job->id + " is " + job->state +
                                                     (IsLive(job->state) ? "; poll it until it "
                                                                           "has finished"
                                                                         : "; it has no result"));
        p.errors.push_back({"/state", "is " + job->state + ", not succeeded"});
        if (IsLive(job->state)) res.set_header("Retry-After", "1");
        return SendProblem(res, p);
      }
      const auto result = service.Result(job->id);
      if (!result) return SendProblem(res, MakeProblem(Code::kInternal, "result missing"));
      // A stored result never changes, so its ETag is strong (the hash of its bytes) and caches
      // may keep it for good.
      const std::string etag = "\"" + jobs::Sha256Hex(*result) + "\"";
      res.set_header("ETag", etag);
      res.set_header("Cache-Control", "public, max-age=31536000, immutable");
      if (req.get_header_value("If-None-Match") == etag) {
        res.status = 304;
        return;
      }
      res.status = 200;
      res.set_content(*result, kJson);
    });
    Add("POST", "/v1/jobs/{id}/cancel", [this](auto&, auto& res, auto& m) {
      const auto outcome = service.Cancel(m[0]);
      if (outcome == jobs::CancelOutcome::kNotFound) return NotFoundJob(res, m[0]);
      const auto job = service.Get(m[0]);
      if (outcome == jobs::CancelOutcome::kFinished) {
        Problem p = MakeProblem(Code::kConflict,
                                "job " + job->id + " has already finished (" + job->state + ")");
        p.errors.push_back({"/state", "is " + job->state});
        return SendProblem(res, p);
      }
      SendJob(res, outcome == jobs::CancelOutcome::kCancelled ? 200 : 202, *job);
    });
    Add("GET", "/v1/kinds", [this](auto&, auto& res, auto&) {
      json items = json::array();
      for (const auto* kind : service.kinds().All()) {
        items.push_back({{"name", kind->name()},
                         {"summary", kind->summary()},
                         {"default_timeout_s", kind->default_timeout_s()},
                         {"links", {{"self", "/v1/kinds/" + kind->name()}}}});
      }
      SendJson(res, 200, {{"items", items}});
    });
    Add("GET", "/v1/kinds/{kind}", [this](auto&, auto& res, auto& m) {
      const auto* kind = service.kinds().Find(m[0]);
      if (kind == nullptr) {
        return SendProblem(res, MakeProblem(Code::kNotFound, "no kind " + std::string(m[0])));
      }
      SendJson(res, 200,
               {{"name", kind->name()},
                {"summary", kind->summary()},
                {"default_timeout_s", kind->default_timeout_s()},
                {"spec_schema", kind->spec_schema().schema()},
                {"result_schema", kind->result_schema().schema()}});
    });
    Add("GET", "/v1/presets",
        [](auto&, auto& res, auto&) { SendJson(res, 200, jobs::PresetsJson()); });
    Add("GET", "/healthz", [this](auto&, auto& res, auto&) {
      const auto counts = service.store().CountByState();
      SendJson(res, 200,
               {{"status", "ok"},
                {"engine_version", jobs::EngineVersion()},
                {"schema_version", service.store().schema_version()},
                {"workers", service.worker_count()},
                {"queue_depth", counts.at("queued")}});
    });
    Add("GET", "/metrics", [this](auto&, auto& res, auto&) {
      res.status = 200;
      res.set_content(service.metrics().Render(service.store().CountByState()),
                      "text/plain; version=0.0.4");
    });
    Add("GET", "/openapi.json", [this](auto&, auto& res, auto&) { SendJson(res, 200, openapi); });
    AddSweepRoutes();
  }

  // Optional Idempotency-Key header; false when it was invalid (and answered).
  bool ReadIdempotencyKey(const httplib::Request& req, httplib::Response& res,
                          std::optional<std::string>& key) {
    if (!req.has_header("Idempotency-Key")) return true;
    key = req.get_header_value("Idempotency-Key");
    if (key->empty() || key->size() > 200) {
      SendProblem(res,
                  MakeProblem(Code::kUnprocessable, "Idempotency-Key must be 1 to 200 characters",
                              {{"/headers/Idempotency-Key", "must be 1 to 200 characters"}}));
      return false;
    }
    return true;
  }

  void SendSweep(const httplib::Request& req, httplib::Response& res, int status,
                 const jobs::SweepRecord& sweep) {
    const auto definition = jobs::SweepDefinition::FromJson(json::parse(sweep.definition));
    const std::string body = SweepToJson(sweep, service.SweepParallelism(definition)).dump();
    const std::string etag = "W/\"" + jobs::Sha256Hex(body).substr(0, 32) + "\"";
    res.set_header("ETag", etag);
    if (sweep.counts.queued + sweep.counts.running > 0) res.set_header("Retry-After", "1");
    if (status == 200 && req.get_header_value("If-None-Match") == etag) {
      res.status = 304;
      return;
    }
    res.status = status;
    res.set_content(body, kJson);
  }

  void NotFoundSweep(httplib::Response& res, const std::string& id) {
    SendProblem(res, MakeProblem(Code::kNotFound, "no sweep " + id));
  }

  void SendSweepTable(const httplib::Request& req, httplib::Response& res, const std::string& id,
                      bool csv) {
    const auto table = service.SweepTable(id);
    if (!table) return NotFoundSweep(res, id);
    res.status = 200;
    if (csv || req.get_header_value("Accept").find("text/csv") != std::string::npos) {
      res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".csv\"");
      res.set_content(jobs::SweepTableCsv(table->definition, table->rows), "text/csv");
    } else {
      res.set_content(jobs::SweepTableJson(table->definition, table->rows), kJson);
    }
  }

  void AddSweepRoutes() {
    Add("POST", "/v1/sweeps", [this](auto& req, auto& res, auto&) {
      auto body = ReadJsonBody(req, res);
      std::optional<std::string> key;
      if (!body || !ReadIdempotencyKey(req, res, key)) return;
      auto outcome = service.SubmitSweep(*body, key);
      if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(res, *problem);
      const auto& submitted = std::get<jobs::SweepSubmitResult>(outcome);
      res.set_header("Location", "/v1/sweeps/" + submitted.sweep.id);
      SendSweep(req, res, submitted.created ? 202 : 200, submitted.sweep);
    });
    Add("GET", "/v1/sweeps", [this](auto& req, auto& res, auto&) { ListSweeps(req, res); });
    Add("GET", "/v1/sweeps/{id}", [this](auto& req, auto& res, auto& m) {
      const auto sweep = service.GetSweep(m[0]);
      if (!sweep) return NotFoundSweep(res, m[0]);
      SendSweep(req, res, 200, *sweep);
    });
    Add("GET", "/v1/sweeps/{id}/table",
        [this](auto& req, auto& res, auto& m) { SendSweepTable(req, res, m[0], false); });
    Add("GET", "/v1/sweeps/{id}/table.csv",
        [this](auto& req, auto& res, auto& m) { SendSweepTable(req, res, m[0], true); });
    Add("POST", "/v1/sweeps/{id}/cancel", [this](auto& req, auto& res, auto& m) {
      const auto sweep = service.CancelSweep(m[0]);
      if (!sweep) return NotFoundSweep(res, m[0]);
      SendSweep(req, res, 202, *sweep);
    });
    Add("POST", "/v1/sweeps/{id}/retry", [this](auto& req, auto& res, auto& m) {
      const auto sweep = service.RetrySweep(m[0]);
      if (!sweep) return NotFoundSweep(res, m[0]);
      SendSweep(req, res, 202, *sweep);
    });
    Add("POST", "/v1/sweeps/{id}/extend", [this](auto& req, auto& res, auto& m) {
      auto body = ReadJsonBody(req, res);
      if (!body) return;
      auto outcome = service.ExtendSweep(m[0], *body);
      if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(res, *problem);
      SendSweep(req, res, 202, std::get<jobs::SweepRecord>(outcome));
    });
  }

  // Shared by the job and sweep listings: kind, tag, limit and cursor (and state, checked here).
  void ParseListFilter(const httplib::Request& req, jobs::ListFilter& filter,
                       engine::FieldErrors& errors) {
    static const std::set<std::string> kStates = {"queued", "running", "succeeded", "failed",
                                                  "cancelled"};
    if (req.has_param("state")) {
      filter.state = req.get_param_value("state");
      if (!kStates.count(*filter.state)) {
        errors.push_back(
            {"/query/state", "must be one of queued, running, succeeded, failed, cancelled"});
      }
    }
    if (req.has_param("kind")) {
      filter.kind = req.get_param_value("kind");
      if (!service.kinds().Find(*filter.kind))
        errors.push_back({"/query/kind", "is not a known kind"});
    }
    if (req.has_param("tag")) filter.tag = req.get_param_value("tag");
    if (req.has_param("limit")) {
      const std::string text = req.get_param_value("limit");
      const bool digits =
          !text.empty() && text.size() <= 4 && std::all_of(text.begin(), text.end(), [](char c) {
            return std::isdigit(static_cast<unsigned char>(c));
          });
      const int limit = digits ? std::stoi(text) : 0;
      if (limit < 1 || limit > 1000) {
        errors.push_back({"/query/limit", "must be an integer from 1 to 1000"});
      } else {
        filter.limit = limit;
      }
    }
    if (req.has_param("cursor")) {
      filter.before_seq = DecodeCursor(req.get_param_value("cursor"));
      if (!filter.before_seq) {
        errors.push_back({"/query/cursor", "is not a cursor this server issued"});
      }
    }
  }

  bool CheckParams(const httplib::Request& req, const std::set<std::string>& known,
                   engine::FieldErrors& errors) {
    for (const auto& [name, value] : req.params) {
      if (!known.count(name)) errors.push_back({"/query/" + name, "is not a known parameter"});
    }
    return errors.empty();
  }

  void ListSweeps(const httplib::Request& req, httplib::Response& res) {
    engine::FieldErrors errors;
    CheckParams(req, {"state", "kind", "tag", "limit", "cursor"}, errors);
    jobs::ListFilter filter;
    ParseListFilter(req, filter, errors);
    if (!errors.empty()) {
      return SendProblem(res,
                         MakeProblem(Code::kUnprocessable, "invalid query parameters", errors));
    }
    // A sweep's state is derived from its children, so the state filter runs over pages here.
    const int limit = filter.limit;
    const auto wanted = filter.state;
    filter.state.reset();
    filter.limit = wanted ? 200 : limit + 1;
    std::vector<json> items;
    std::optional<std::int64_t> last_seq;
    bool more = false;
    for (;;) {
      auto rows = service.ListSweeps(filter);
      for (const auto& r : rows) {
        const auto d = jobs::SweepDefinition::FromJson(json::parse(r.definition));
        json item = SweepToJson(r, service.SweepParallelism(d));
        if (wanted && item["state"] != *wanted) continue;
        if (static_cast<int>(items.size()) == limit) {
          more = true;
          break;
        }
        items.push_back(std::move(item));
        last_seq = r.seq;
      }
      if (more || static_cast<int>(rows.size()) < filter.limit || rows.empty()) break;
      filter.before_seq = rows.back().seq;
    }
    json next =
        more && last_seq ? json(Base64UrlEncode("s" + std::to_string(*last_seq))) : json(nullptr);
    SendJson(res, 200, {{"items", items}, {"next_cursor", next}});
  }

  void ListJobs(const httplib::Request& req, httplib::Response& res) {
    engine::FieldErrors errors;
    CheckParams(req, {"state", "kind", "tag", "limit", "cursor", "sweep"}, errors);
    jobs::ListFilter filter;
    ParseListFilter(req, filter, errors);
    if (req.has_param("sweep")) filter.sweep = req.get_param_value("sweep");
    if (!errors.empty()) {
      return SendProblem(res,
                         MakeProblem(Code::kUnprocessable, "invalid query parameters", errors));
    }
    const int limit = filter.limit;
    filter.limit = limit + 1;  // one extra row tells whether there is a next page
    auto rows = service.List(filter);
    std::string body = "{\"items\":[";
    for (int i = 0; i < static_cast<int>(rows.size()) && i < limit; ++i) {
      if (i > 0) body += ',';
      body += jobs::JobJsonText(rows[i]);
    }
    json next = nullptr;
    if (static_cast<int>(rows.size()) > limit) {
      next = Base64UrlEncode("s" + std::to_string(rows[limit - 1].seq));
    }
    body += "],\"next_cursor\":" + next.dump() + "}";
    res.status = 200;
    res.set_content(body, kJson);
  }
};

HttpApi::HttpApi(jobs::JobService& service, ApiOptions options)
    : impl_(std::make_unique<Impl>(service, options)) {}
HttpApi::~HttpApi() = default;

int HttpApi::Bind(const std::string& host, int port) {
  if (port == 0) return impl_->server.bind_to_any_port(host);
  return impl_->server.bind_to_port(host, port) ? port : -1;
}
bool HttpApi::Listen() { return impl_->server.listen_after_bind(); }
void HttpApi::Stop() { impl_->server.stop(); }

}  // namespace cablessail::api
