#include "api/http_api.hpp"

#include <httplib.h>

#include <functional>
#include <set>
#include <vector>

#include "api/elastic_pool.hpp"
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
  // Details may quote the client's bytes; bad UTF-8 is replaced, never a reason to throw.
  res.set_content(p.ToJson().dump(-1, ' ', false, json::error_handler_t::replace), kProblemJson);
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

// Strict UTF-8 (no overlongs, surrogates or code points past U+10FFFF) without control
// characters: what a path, a query or a header value may carry here.
bool IsCleanText(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++i;
      continue;
    }
    const size_t extra = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : 1;
    if (c < 0xc2 || c > 0xf4 || i + extra >= s.size()) return false;
    std::uint32_t cp = c & (0x3fu >> extra);
    for (size_t k = 1; k <= extra; ++k) {
      const auto next = static_cast<unsigned char>(s[i + k]);
      if ((next & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (next & 0x3fu);
    }
    if ((extra == 2 && cp < 0x800) || (extra == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
        (cp >= 0xd800 && cp <= 0xdfff)) {
      return false;
    }
    i += extra + 1;
  }
  return true;
}

// The request's first field that is not clean text, as a JSON pointer ("" when all are clean).
std::string FirstUncleanField(const httplib::Request& req) {
  if (!IsCleanText(req.path)) return "/path";
  for (const auto& [name, value] : req.params) {
    if (!IsCleanText(name) || !IsCleanText(value)) return "/query";
  }
  for (const auto& [name, value] : req.headers) {
    if (!IsCleanText(name)) return "/headers";
    // Header values may carry tabs (RFC 9110 field-content); other controls and bad UTF-8 not.
    std::string v = value;
    std::replace(v.begin(), v.end(), '\t', ' ');
    if (!IsCleanText(v)) return "/headers/" + name;
  }
  return "";
}

// Methods kept as metric labels; anything else counts as "other", so a client cannot grow the
// exposition with made-up methods.
std::string MethodLabel(const std::string& method) {
  static const std::set<std::string> kKnown = {"GET",    "HEAD",    "POST", "PUT",
                                               "DELETE", "OPTIONS", "PATCH"};
  return kKnown.count(method) ? method : "other";
}

// Keys are opaque tokens (UUIDs, base64). httplib percent-decodes header values before we see
// them, so "%" is not allowed: the proxy in deploy/ rejects a raw "%" before it gets here.
bool IsIdempotencyKey(const std::string& key) {
  return !key.empty() && key.size() <= 200 && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._:~+/=-", c) != nullptr;
  });
}

bool ChangesState(const std::string& method) {
  return method != "GET" && method != "HEAD" && method != "OPTIONS";
}

}  // namespace

struct HttpApi::Impl {
  // Path parameters in route order ({id}, {kind}).
  using Params = std::vector<std::string>;
  using Handler = std::function<void(const httplib::Request&, httplib::Response&, const Params&,
                                     const std::string& body)>;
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
  socket_t listen_socket = INVALID_SOCKET;
  std::vector<Route> routes;
  json openapi;

  Impl(jobs::JobService& s, ApiOptions o) : service(s), options(o) {
    openapi = BuildOpenApi(service.kinds());
    AddRoutes();
    server.new_task_queue = [n = options.http_threads] { return new ElasticPool(n); };
    server.set_payload_max_length(options.max_body_bytes);
    server.set_keep_alive_max_count(100000);
    server.set_keep_alive_timeout(options.keep_alive_timeout_s);
    server.set_read_timeout(options.read_timeout_s);
    server.set_tcp_nodelay(true);
    // httplib listens with a backlog of 5; keep its listening socket to widen that after bind.
    server.set_socket_options([this](socket_t sock) {
      httplib::default_socket_options(sock);
      listen_socket = sock;
    });
    // Every response, problems included: no MIME sniffing, no active content, no framing.
    server.set_default_headers(
        {{"X-Content-Type-Options", "nosniff"},
         {"Content-Security-Policy", "default-src 'none'; frame-ancestors 'none'"},
         {"Referrer-Policy", "no-referrer"}});
    const auto dispatch = [this](const httplib::Request& req, httplib::Response& res) {
      Dispatch(req, res, req.body);
    };
    // Bodies are read through our own receiver, so --max-body-bytes holds for chunked bodies too
    // (httplib checks the limit only against Content-Length).
    const auto dispatch_with_body = [this](const httplib::Request& req, httplib::Response& res,
                                           const httplib::ContentReader& reader) {
      std::string body;
      bool too_large = false;
      const bool read = reader([&](const char* data, size_t length) {
        if (body.size() + length > options.max_body_bytes) {
          too_large = true;
          return false;
        }
        body.append(data, length);
        return true;
      });
      // httplib refuses a Content-Length over the limit itself (status 413, receiver not called).
      too_large = too_large || (!read && res.status == 413);
      if (too_large) {
        res.set_header("Connection", "close");  // the rest of the body is never read
        SendProblem(res, TooLarge());
        service.metrics().ObserveRequest("unmatched", MethodLabel(req.method), res.status);
        return;
      }
      Dispatch(req, res, body);
    };
    for (const char* pattern : {".*"}) {
      server.Get(pattern, dispatch);
      server.Options(pattern, dispatch);
      server.Post(pattern, dispatch_with_body);
      server.Put(pattern, dispatch_with_body);
      server.Patch(pattern, dispatch_with_body);
      server.Delete(pattern, dispatch_with_body);
    }
    // httplib's own errors (413, 414, 400 on a broken request line) become problems too.
    server.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          const int status = res.status;
          Problem p = MakeProblem(jobs::CodeForHttpStatus(status),
                                  "the server could not handle the request");
          if (status == 413) {
            p = TooLarge();
          } else if (status == 414) {
            p.detail = "the request line is longer than this server reads";
          } else if (status == 400) {
            p.detail = "the HTTP request is malformed";
          } else if (status == 404) {
            p.detail = "no such route";
          }
          SendProblem(res, p);
          res.status = status;
          service.metrics().ObserveRequest("unmatched", MethodLabel(req.method), status);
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

  Problem TooLarge() const {
    return MakeProblem(Code::kPayloadTooLarge, "the request body exceeds the limit of " +
                                                   std::to_string(options.max_body_bytes) +
                                                   " bytes");
  }

  void Add(std::string method, std::string name, Handler handler) {
    auto segments = Split(name);
    routes.push_back({std::move(method), std::move(name), std::move(segments), std::move(handler)});
  }

  void Dispatch(const httplib::Request& req, httplib::Response& res, const std::string& body) {
    std::string route_name = "unmatched";
    try {
      route_name = Route(req, res, body);
    } catch (const jobs::SqliteError& e) {
      // The store could not write: nothing was changed, so the client may simply retry.
      res.set_header("Retry-After", "5");
      SendProblem(res, e.disk_full()
                           ? MakeProblem(Code::kInsufficientStorage,
                                         "the database's disk is full; nothing was stored. "
                                         "Retry later")
                           : MakeProblem(Code::kUnavailable,
                                         std::string("the database cannot be written now (") +
                                             e.what() + "); nothing was stored. Retry later"));
    } catch (const std::exception& e) {
      SendProblem(res, MakeProblem(Code::kInternal, std::string("internal error: ") + e.what()));
    }
    service.metrics().ObserveRequest(route_name, MethodLabel(req.method), res.status);
  }

  // Matches a route and runs its handler; returns the route's name for metrics.
  std::string Route(const httplib::Request& req, httplib::Response& res, const std::string& body) {
    if (const auto field = FirstUncleanField(req); !field.empty()) {
      SendProblem(res, MakeProblem(Code::kBadRequest,
                                   "the request's " + field.substr(1) +
                                       " is not valid UTF-8 or contains control characters",
                                   {{field, "must be valid UTF-8 without control characters"}}));
      return "unmatched";
    }
    std::set<std::string> allowed;
    const auto segments = Split(req.path);
    Params match;
    for (const auto& route : routes) {
      if (req.path.empty() || req.path[0] != '/' || !Match(route, segments, match)) continue;
      if (route.method != req.method) {
        allowed.insert(route.method);
        continue;
      }
      if (ChangesState(req.method) && !PassesForgeryGuard(req, res)) return route.name;
      route.handler(req, res, match, body);
      return route.name;
    }
    if (!allowed.empty()) {
      std::string allow;
      for (const auto& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
      res.set_header("Allow", allow);
      SendProblem(res, MakeProblem(Code::kMethodNotAllowed, MethodLabel(req.method) +
                                                                " is not allowed on " + req.path +
                                                                "; allowed: " + allow));
    } else {
      SendProblem(res, MakeProblem(Code::kNotFound, "no route " + req.path));
    }
    return "unmatched";
  }

  // A browser sends a cross-site form or a no-cors fetch with a "simple" content type and no
  // custom header, and only those need no CORS preflight (which this server never grants). So a
  // state-changing request must carry a JSON body or an X-Requested-With header.
  bool PassesForgeryGuard(const httplib::Request& req, httplib::Response& res) {
    const std::string type = req.get_header_value("Content-Type");
    if (IsJsonMediaType(type) || req.has_header("X-Requested-With")) return true;
    if (!type.empty()) {
      SendProblem(res, MakeProblem(Code::kUnsupportedMediaType,
                                   "send the body as JSON with Content-Type: application/json "
                                   "(got '" +
                                       type + "')",
                                   {{"/headers/Content-Type", "must be application/json"}}));
    } else {
      SendProblem(res, MakeProblem(Code::kForbidden,
                                   "a " + req.method +
                                       " without a JSON body needs an "
                                       "X-Requested-With header (cross-site request guard)",
                                   {{"/headers/X-Requested-With", "is required"}}));
    }
    return false;
  }

  // Reads a JSON body, answering 415/400 itself; nullopt when it did.
  std::optional<json> ReadJsonBody(const httplib::Request& req, httplib::Response& res,
                                   const std::string& body) {
    if (!IsJsonMediaType(req.get_header_value("Content-Type"))) {
      SendProblem(res, MakeProblem(Code::kUnsupportedMediaType,
                                   "send the body as JSON with Content-Type: application/json "
                                   "(got '" +
                                       req.get_header_value("Content-Type") + "')"));
      return std::nullopt;
    }
    try {
      return json::parse(body);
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
    Add("POST", "/v1/jobs", [this](auto& req, auto& res, auto&, auto& text) {
      auto body = ReadJsonBody(req, res, text);
      if (!body) return;
      std::optional<std::string> key;
      if (req.has_header("Idempotency-Key")) {
        key = req.get_header_value("Idempotency-Key");
        if (!IsIdempotencyKey(*key)) {
          constexpr const char* kRule =
              "must be 1 to 200 characters of letters, digits and . _ : ~ + / = -";
          SendProblem(res,
                      MakeProblem(Code::kUnprocessable, std::string("Idempotency-Key ") + kRule,
                                  {{"/headers/Idempotency-Key", kRule}}));
          return;
        }
      }
      auto outcome = service.Submit(*body, key);
      if (auto* problem = std::get_if<Problem>(&outcome)) {
        SendProblem(res, *problem);
        return;
      }
      const auto& submitted = std::get<jobs::SubmitResult>(outcome);
      res.set_header("Location", "/v1/jobs/" + submitted.job.id);
      SendJob(res, submitted.created ? 202 : 200, submitted.job);
    });
    Add("GET", "/v1/jobs", [this](auto& req, auto& res, auto&, auto&) { ListJobs(req, res); });
    Add("GET", "/v1/jobs/{id}", [this](auto& req, auto& res, auto& m, auto&) {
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
    Add("GET", "/v1/jobs/{id}/result", [this](auto&, auto& res, auto& m, auto&) {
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
      res.status = 200;
      res.set_content(*result, kJson);
    });
    Add("POST", "/v1/jobs/{id}/cancel", [this](auto&, auto& res, auto& m, auto&) {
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
    Add("GET", "/v1/kinds", [this](auto&, auto& res, auto&, auto&) {
      json items = json::array();
      for (const auto* kind : service.kinds().All()) {
        items.push_back({{"name", kind->name()},
                         {"summary", kind->summary()},
                         {"default_timeout_s", kind->default_timeout_s()},
                         {"links", {{"self", "/v1/kinds/" + kind->name()}}}});
      }
      SendJson(res, 200, {{"items", items}});
    });
    Add("GET", "/v1/kinds/{kind}", [this](auto&, auto& res, auto& m, auto&) {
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
        [](auto&, auto& res, auto&, auto&) { SendJson(res, 200, jobs::PresetsJson()); });
    Add("GET", "/healthz", [this](auto&, auto& res, auto&, auto&) {
      const auto counts = service.store().CountByState();
      const bool disk_full = service.store().disk_full();
      SendJson(res, 200,
               {{"status", disk_full ? "degraded" : "ok"},
                {"disk_full", disk_full},
                {"engine_version", jobs::EngineVersion()},
                {"schema_version", service.store().schema_version()},
                {"workers", service.worker_count()},
                {"queue_depth", counts.at("queued")}});
    });
    Add("GET", "/metrics", [this](auto&, auto& res, auto&, auto&) {
      res.status = 200;
      res.set_content(service.metrics().Render(service.store().CountByState()) +
                          jobs::RenderStoreStats(service.store().Stats()),
                      "text/plain; version=0.0.4");
    });
    Add("GET", "/openapi.json",
        [this](auto&, auto& res, auto&, auto&) { SendJson(res, 200, openapi); });
  }

  void ListJobs(const httplib::Request& req, httplib::Response& res) {
    static const std::set<std::string> kStates = {"queued", "running", "succeeded", "failed",
                                                  "cancelled"};
    static const std::set<std::string> kParams = {"state", "kind", "tag", "limit", "cursor"};
    engine::FieldErrors errors;
    for (const auto& [name, value] : req.params) {
      if (!kParams.count(name)) errors.push_back({"/query/" + name, "is not a known parameter"});
    }
    jobs::ListFilter filter;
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
  const int bound = port == 0 ? impl_->server.bind_to_any_port(host)
                              : (impl_->server.bind_to_port(host, port) ? port : -1);
  // listen() again on a listening socket only changes its backlog (Linux, BSD).
  if (bound > 0 && impl_->listen_socket != INVALID_SOCKET) {
    ::listen(impl_->listen_socket, impl_->options.listen_backlog);
  }
  return bound;
}
bool HttpApi::Listen() { return impl_->server.listen_after_bind(); }
void HttpApi::Stop() { impl_->server.stop(); }

}  // namespace cablessail::api
