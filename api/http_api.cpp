#include "api/http_api.hpp"

#include <httplib.h>

#include <strings.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "api/compression.hpp"
#include "api/elastic_pool.hpp"
#include "api/job_json.hpp"
#include "api/list_query.hpp"
#include "api/result_stream.hpp"
#include "api/static_assets.hpp"
#include "api/sweep_json.hpp"
#include "jobs/auth/auth.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/results/compare.hpp"
#include "jobs/kinds/presets.hpp"
#include "jobs/core/request.hpp"
#include "jobs/core/schema.hpp"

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

// The query as sent: httplib keeps only the text up to a value's second '=', which would cut
// `where=/spec/name=x`; here a value is everything after the first '='.
QueryParams RawQuery(const httplib::Request& req) {
  QueryParams out;
  const auto q = req.target.find('?');
  if (q == std::string::npos) return out;
  const std::string query = req.target.substr(q + 1);
  for (size_t start = 0; start < query.size();) {
    const size_t amp = std::min(query.find('&', start), query.size());
    const std::string item = query.substr(start, amp - start);
    start = amp + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    out.emplace(
        httplib::detail::decode_url(item.substr(0, eq), true),
        eq == std::string::npos ? "" : httplib::detail::decode_url(item.substr(eq + 1), true));
  }
  return out;
}

std::string State(const jobs::JobRecord& job) { return std::string(jobs::StateName(job.state)); }

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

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
  static const auto& kKnown =
      *new const std::set<std::string>{"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH"};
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
  using Principal = jobs::Principal;
  using Handler = std::function<void(const httplib::Request&, httplib::Response&, const Params&,
                                     const Principal&)>;
  // Who may call a route: anyone, /metrics (open by flag), or a token of at least this role.
  enum class Access { kOpen, kMetrics, kReader, kWriter, kAdmin };
  struct Route {
    std::string method, name;
    std::vector<std::string> segments;  // "{...}" matches one segment of [A-Za-z0-9_-]{1,64}
    Access access;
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
  std::unique_ptr<httplib::Server> server_owner;
  httplib::Server& server;
  socket_t listen_socket = INVALID_SOCKET;
  std::vector<Route> routes;
  json openapi;
  jobs::Authenticator authenticator;
  jobs::RateLimiter submit_limiter;
  StaticAssets dashboard{options.web_root};  // answers GET / and its files after the routes

  static std::unique_ptr<httplib::Server> MakeServer(const ApiOptions& o) {
    if (o.tls_cert.empty()) return std::make_unique<httplib::Server>();
    auto tls = std::make_unique<httplib::SSLServer>(o.tls_cert.c_str(), o.tls_key.c_str());
    if (!tls->is_valid()) {
      throw std::runtime_error("cannot use TLS certificate " + o.tls_cert + " and key " +
                               o.tls_key + " (unreadable, not PEM, or they do not match)");
    }
    return tls;
  }

  Impl(jobs::JobService& s, ApiOptions o)
      : service(s),
        options(o),
        server_owner(MakeServer(o)),
        server(*server_owner),
        authenticator(s.store(), o.auth_cache_s),
        submit_limiter(o.submit_rate_per_s, o.submit_burst) {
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
      Dispatch(req, res);
      BeforeWrite(req, res);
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
      // httplib leaves req.body empty when a content reader is used; the request object is
      // its own (not const), so the handlers read the body we collected from there.
      const_cast<httplib::Request&>(req).body = std::move(body);
      Dispatch(req, res);
      BeforeWrite(req, res);
    };
    // RFC 9112 §6.3: a request with neither Content-Length nor Transfer-Encoding has an empty
    // body. httplib 0.11 instead reads such a POST until the connection's read timeout (5 s) and
    // answers 400, so `curl -X POST .../cancel` hung. The pre-routing hook runs before httplib
    // reads any body, so bodiless requests are dispatched here with an empty body.
    server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (req.has_header("Content-Length") || req.has_header("Transfer-Encoding"))
        return httplib::Server::HandlerResponse::Unhandled;
      Dispatch(req, res);
      BeforeWrite(req, res);
      return httplib::Server::HandlerResponse::Handled;
    });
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

  void Add(std::string method, std::string name, Access access, Handler handler) {
    auto segments = Split(name);
    routes.push_back(
        {std::move(method), std::move(name), std::move(segments), access, std::move(handler)});
  }

  // The principal of a request, or nullopt after answering 401/403 itself. Problems never echo
  // the presented token.
  std::optional<Principal> Authorize(const Route& route, const httplib::Request& req,
                                     httplib::Response& res) {
    if (!options.auth_required || route.access == Access::kOpen ||
        (route.access == Access::kMetrics && options.metrics_open)) {
      return Principal::Local();
    }
    const std::string header = req.get_header_value("Authorization");
    std::string token;
    if (header.size() > 7 && strncasecmp(header.c_str(), "Bearer ", 7) == 0) {
      token = header.substr(7);
    }
    const auto outcome = authenticator.Authenticate(token);
    if (const auto* error = std::get_if<jobs::AuthError>(&outcome)) {
      static const char* const kWhy[] = {
          "send Authorization: Bearer <token> (create one with `cablessail token create`)",
          "the bearer token is not valid", "the bearer token has been revoked"};
      res.set_header("WWW-Authenticate", "Bearer realm=\"cablessail\"");
      SendProblem(res, MakeProblem(Code::kUnauthorized, kWhy[static_cast<int>(*error)]));
      return std::nullopt;
    }
    const auto& who = std::get<Principal>(outcome);
    const jobs::Role need = route.access == Access::kAdmin    ? jobs::Role::kAdmin
                            : route.access == Access::kWriter ? jobs::Role::kWriter
                                                              : jobs::Role::kReader;
    if (!who.Has(need)) {
      SendProblem(res, MakeProblem(Code::kForbidden, std::string(req.method) + " " + route.name +
                                                         " needs the " + jobs::RoleName(need) +
                                                         " role; this token is " +
                                                         jobs::RoleName(who.role)));
      return std::nullopt;
    }
    return who;
  }

  void Dispatch(const httplib::Request& req, httplib::Response& res) {
    const auto start = std::chrono::steady_clock::now();
    std::string route_name = "unmatched";
    try {
      route_name = Route(req, res);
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
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    service.metrics().ObserveRequest(route_name, MethodLabel(req.method), res.status, elapsed_s);
  }

  // Matches a route, checks who may call it and runs its handler; returns the route's name.
  std::string Route(const httplib::Request& req, httplib::Response& res) {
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
      // HEAD is GET without the body (httplib drops it when writing the response).
      const bool same =
          route.method == req.method || (req.method == "HEAD" && route.method == "GET");
      if (!same) {
        allowed.insert(route.method);
        if (route.method == "GET") allowed.insert("HEAD");
        continue;
      }
      if (ChangesState(req.method) && !PassesForgeryGuard(req, res)) return route.name;
      if (const auto who = Authorize(route, req, res)) route.handler(req, res, match, *who);
      return route.name;
    }
    if (!allowed.empty()) {
      std::string allow;
      for (const auto& m : allowed) allow += (allow.empty() ? "" : ", ") + m;
      res.set_header("Allow", allow);
      SendProblem(res, MakeProblem(Code::kMethodNotAllowed, MethodLabel(req.method) +
                                                                " is not allowed on " + req.path +
                                                                "; allowed: " + allow));
    } else if (dashboard.Serve(req, res)) {
      return "dashboard";
    } else {
      SendProblem(res, MakeProblem(Code::kNotFound, "no route " + req.path));
    }
    return "unmatched";
  }

  // A browser sends a cross-site form or a no-cors fetch with a "simple" content type and no
  // custom header, and only those need no CORS preflight (which this server never grants). So a
  // state-changing request must carry a JSON body, an X-Requested-With header or a bearer token
  // (a browser never attaches one by itself, so such a request cannot be forged cross-site).
  bool PassesForgeryGuard(const httplib::Request& req, httplib::Response& res) {
    const std::string type = req.get_header_value("Content-Type");
    if (IsJsonMediaType(type) || req.has_header("X-Requested-With") ||
        req.has_header("Authorization"))
      return true;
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
    if (jobs::IsLive(job.state)) res.set_header("Retry-After", "1");
    res.status = status;
    res.set_content(JobJsonText(job), kJson);
  }

  void NotFoundJob(httplib::Response& res, const std::string& id) {
    SendProblem(res, MakeProblem(Code::kNotFound, "no job " + id));
  }

  void AddRoutes() {
    Add("POST", "/v1/jobs", Access::kWriter, [this](auto& req, auto& res, auto&, auto& who) {
      if (!who.token_id.empty()) {
        if (const double wait_s = submit_limiter.Take(who.token_id); wait_s > 0) {
          res.set_header("Retry-After", std::to_string(static_cast<int>(std::ceil(wait_s))));
          return SendProblem(
              res, MakeProblem(Code::kTooManyRequests,
                               "this token submits faster than its limit of " +
                                   FormatNumber(options.submit_rate_per_s) + " jobs/s (burst " +
                                   FormatNumber(options.submit_burst) + ")"));
        }
      }
      auto body = ReadJsonBody(req, res);
      if (!body) return;
      std::optional<std::string> key;
      if (!ReadIdempotencyKey(req, res, key)) return;
      auto outcome = service.Submit(*body, key, who);
      if (auto* problem = std::get_if<Problem>(&outcome)) {
        SendProblem(res, *problem);
        return;
      }
      const auto& submitted = std::get<jobs::SubmitResult>(outcome);
      res.set_header("Location", "/v1/jobs/" + submitted.job.id);
      SendJob(res, submitted.created ? 202 : 200, submitted.job);
    });
    Add("GET", "/v1/jobs", Access::kReader,
        [this](auto& req, auto& res, auto&, auto& who) { ListJobs(req, res, who); });
    Add("GET", "/v1/jobs/{id}", Access::kReader, [this](auto& req, auto& res, auto& m, auto& who) {
      const auto job = service.Get(m[0], who);
      if (!job) return NotFoundJob(res, m[0]);
      const std::string etag = "\"" + job->id + "." + std::to_string(job->version) + "\"";
      if (req.get_header_value("If-None-Match") == etag) {
        res.status = 304;
        res.set_header("ETag", etag);
        if (jobs::IsLive(job->state)) res.set_header("Retry-After", "1");
        return;
      }
      SendJob(res, 200, *job);
    });
    Add("GET", "/v1/jobs/{id}/result", Access::kReader,
        [this](auto& req, auto& res, auto& m, auto& who) {
          const auto job = service.Get(m[0], who);
          if (!job) return NotFoundJob(res, m[0]);
          if (job->state != jobs::JobState::kSucceeded) {
            Problem p =
                MakeProblem(Code::kConflict, "job " + job->id + " is " + State(*job) +
                                                 (jobs::IsLive(job->state) ? "; poll it until it "
                                                                             "has finished"
                                                                           : "; it has no result"));
            p.errors.push_back({"/state", "is " + State(*job) + ", not succeeded"});
            if (jobs::IsLive(job->state)) res.set_header("Retry-After", "1");
            return SendProblem(res, p);
          }
          auto stored = service.ResultLocation(job->id, who);
          if (!stored) return SendProblem(res, MakeProblem(Code::kInternal, "result missing"));
          if (!req.params.empty()) {
            return SendTable(req, res, service.ResultText(std::move(*stored)));
          }
          SendResult(req, res, *stored);
        });
    Add("POST", "/v1/jobs/{id}/cancel", Access::kWriter,
        [this](auto&, auto& res, auto& m, auto& who) {
          const auto outcome = service.Cancel(m[0], who);
          if (outcome == jobs::CancelOutcome::kNotFound) return NotFoundJob(res, m[0]);
          if (outcome == jobs::CancelOutcome::kForbidden) return NotOwner(res, m[0], who);
          const auto job = service.Get(m[0], who);
          if (outcome == jobs::CancelOutcome::kFinished) {
            Problem p = MakeProblem(
                Code::kConflict, "job " + job->id + " has already finished (" + State(*job) + ")");
            p.errors.push_back({"/state", "is " + State(*job)});
            return SendProblem(res, p);
          }
          SendJob(res, outcome == jobs::CancelOutcome::kCancelled ? 200 : 202, *job);
        });
    AddTeamRoutes();
    Add("GET", "/v1/kinds", Access::kReader, [this](auto&, auto& res, auto&, auto&) {
      json items = json::array();
      for (const auto* kind : service.kinds().All()) {
        items.push_back({{"name", kind->name()},
                         {"summary", kind->summary()},
                         {"default_timeout_s", kind->default_timeout_s()},
                         {"links", {{"self", "/v1/kinds/" + kind->name()}}}});
      }
      SendJson(res, 200, {{"items", items}});
    });
    Add("GET", "/v1/kinds/{kind}", Access::kReader, [this](auto&, auto& res, auto& m, auto&) {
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
    Add("GET", "/v1/presets", Access::kReader,
        [](auto&, auto& res, auto&, auto&) { SendJson(res, 200, jobs::PresetsJson()); });
    Add("GET", "/healthz", Access::kOpen, [this](auto&, auto& res, auto&, auto&) {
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
    Add("GET", "/metrics", Access::kMetrics, [this](auto&, auto& res, auto&, auto&) {
      res.status = 200;
      res.set_content(service.metrics().Render(service.store().CountByState()) +
                          jobs::RenderStoreStats(service.store().Stats()),
                      "text/plain; version=0.0.4");
    });
    Add("GET", "/openapi.json", Access::kOpen,
        [this](auto&, auto& res, auto&, auto&) { SendJson(res, 200, openapi); });
    AddSweepRoutes();
  }

  // Optional Idempotency-Key header; false when it was invalid (and answered).
  bool ReadIdempotencyKey(const httplib::Request& req, httplib::Response& res,
                          std::optional<std::string>& key) {
    if (!req.has_header("Idempotency-Key")) return true;
    key = req.get_header_value("Idempotency-Key");
    if (!IsIdempotencyKey(*key)) {
      constexpr const char* kRule =
          "must be 1 to 200 characters of letters, digits and . _ : ~ + / = -";
      SendProblem(res, MakeProblem(Code::kUnprocessable, std::string("Idempotency-Key ") + kRule,
                                   {{"/headers/Idempotency-Key", kRule}}));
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
                      bool csv, const Principal& who) {
    const auto table = service.SweepTable(id, who);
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
    Add("POST", "/v1/sweeps", Access::kWriter, [this](auto& req, auto& res, auto&, auto& who) {
      auto body = ReadJsonBody(req, res);
      std::optional<std::string> key;
      if (!body || !ReadIdempotencyKey(req, res, key)) return;
      auto outcome = service.SubmitSweep(*body, key, who);
      if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(res, *problem);
      const auto& submitted = std::get<jobs::SweepSubmitResult>(outcome);
      res.set_header("Location", "/v1/sweeps/" + submitted.sweep.id);
      SendSweep(req, res, submitted.created ? 202 : 200, submitted.sweep);
    });
    Add("GET", "/v1/sweeps", Access::kReader,
        [this](auto& req, auto& res, auto&, auto& who) { ListSweeps(req, res, who); });
    Add("GET", "/v1/sweeps/{id}", Access::kReader,
        [this](auto& req, auto& res, auto& m, auto& who) {
          const auto sweep = service.GetSweep(m[0], who);
          if (!sweep) return NotFoundSweep(res, m[0]);
          SendSweep(req, res, 200, *sweep);
        });
    Add("GET", "/v1/sweeps/{id}/table", Access::kReader,
        [this](auto& req, auto& res, auto& m, auto& who) {
          SendSweepTable(req, res, m[0], false, who);
        });
    Add("GET", "/v1/sweeps/{id}/table.csv", Access::kReader,
        [this](auto& req, auto& res, auto& m, auto& who) {
          SendSweepTable(req, res, m[0], true, who);
        });
    // cancel, retry, extend: one shape (the service checks project and ownership).
    const auto change = [this](auto call) {
      return [this, call](const httplib::Request& req, httplib::Response& res, const Params& m,
                          const Principal& who) {
        auto outcome = call(req, res, m[0], who);
        if (!outcome) return;  // answered already (a bad body)
        if (auto* problem = std::get_if<Problem>(&*outcome)) return SendProblem(res, *problem);
        SendSweep(req, res, 202, std::get<jobs::SweepRecord>(*outcome));
      };
    };
    using Outcome = std::optional<std::variant<jobs::SweepRecord, Problem>>;
    Add("POST", "/v1/sweeps/{id}/cancel", Access::kWriter,
        change([this](auto&, auto&, const std::string& id, auto& who) -> Outcome {
          return service.CancelSweep(id, who);
        }));
    Add("POST", "/v1/sweeps/{id}/retry", Access::kWriter,
        change([this](auto&, auto&, const std::string& id, auto& who) -> Outcome {
          return service.RetrySweep(id, who);
        }));
    Add("POST", "/v1/sweeps/{id}/extend", Access::kWriter,
        change([this](auto& req, auto& res, const std::string& id, auto& who) -> Outcome {
          auto body = ReadJsonBody(req, res);
          if (!body) return std::nullopt;
          return service.ExtendSweep(id, *body, who);
        }));
  }

  // Shared by the job and sweep listings: kind, tag, limit and cursor (and state, checked here).
  void ParseListFilter(const httplib::Request& req, jobs::ListFilter& filter,
                       engine::FieldErrors& errors) {
    if (req.has_param("state")) {
      filter.state = jobs::ParseState(req.get_param_value("state"));
      if (!filter.state) {
        errors.push_back({"/query/state", "must be one of " + jobs::StateNames()});
      }
    }
    if (req.has_param("kind")) {
      filter.kind = req.get_param_value("kind");
      if (!service.kinds().Find(*filter.kind))
        errors.push_back({"/query/kind", "is not a known kind"});
    }
    if (req.has_param("tag")) filter.tags = {req.get_param_value("tag")};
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
      filter.before_seq = DecodeSeqCursor(req.get_param_value("cursor"));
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

  void ListSweeps(const httplib::Request& req, httplib::Response& res, const Principal& who) {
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
      auto rows = service.ListSweeps(filter, who);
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
        more && last_seq ? json(jobs::Base64Url("s" + std::to_string(*last_seq))) : json(nullptr);
    SendJson(res, 200, {{"items", items}, {"next_cursor", next}});
  }

  void ListJobs(const httplib::Request& req, httplib::Response& res, const Principal& who) {
    jobs::ListFilter filter;
    bool summary = false;
    const auto errors = ParseListQuery(RawQuery(req), service.kinds(), filter, summary);
    if (!errors.empty()) {
      return SendProblem(res,
                         MakeProblem(Code::kUnprocessable, "invalid query parameters", errors));
    }
    const int limit = filter.limit;
    filter.limit = limit + 1;  // one extra row tells whether there is a next page
    auto rows = service.List(filter, who);
    filter.limit = limit;
    std::string body = "{\"items\":[";
    for (int i = 0; i < static_cast<int>(rows.size()) && i < limit; ++i) {
      if (i > 0) body += ',';
      body += JobJsonText(rows[i], summary);
    }
    json next = nullptr;
    if (static_cast<int>(rows.size()) > limit) next = NextCursor(filter, rows[limit - 1], limit);
    body += "],\"next_cursor\":" + next.dump() + "}";
    res.status = 200;
    res.set_content(body, kJson);
  }

  void NotOwner(httplib::Response& res, const std::string& id, const Principal& who) {
    SendProblem(res, MakeProblem(Code::kForbidden, "job " + id + " was created by another user; " +
                                                       jobs::RoleName(who.role) +
                                                       "s change only their own jobs"));
  }

  // A stored result never changes, so its ETag is strong (the SHA-256 of its bytes, stored with
  // an artifact) and the client may keep it for good (private: a result belongs to a project).
  // An artifact is streamed from its file.
  void SendResult(const httplib::Request& req, httplib::Response& res,
                  const jobs::StoredResult& stored) {
    const auto& artifact = stored.artifact;
    const std::string etag =
        "\"" + (artifact ? artifact->sha256 : jobs::Sha256Hex(stored.text)) + "\"";
    // (on a result sent or not modified only, never on a problem)
    const auto cacheable = [&] {
      res.set_header("ETag", etag);
      res.set_header("Cache-Control", "private, max-age=31536000, immutable");
    };
    if (req.get_header_value("If-None-Match") == etag) {
      cacheable();
      res.status = 304;
      return;
    }
    const std::int64_t size =
        artifact ? artifact->bytes : static_cast<std::int64_t>(stored.text.size());
    auto& ranges = const_cast<httplib::Request&>(req).ranges;  // httplib's own, as BeforeWrite
    const auto kept = SatisfiableRanges(ranges, size);
    if (!ranges.empty() && kept.empty()) {
      res.set_header("Content-Range", "bytes */" + std::to_string(size));
      Problem p = MakeProblem(Code::kRangeNotSatisfiable,
                              "the result has " + std::to_string(size) +
                                  " bytes; the Range asks for bytes outside them");
      p.errors.push_back({"/headers/Range", "lies outside bytes 0-" + std::to_string(size - 1)});
      return SendProblem(res, p);
    }
    // httplib 0.11 labels each part of a multipart answer from a streamed body "/0" for its
    // size, so an artifact answers one range at most (a server may ignore Range: RFC 9110 §14.2).
    ranges = artifact && kept.size() > 1 ? httplib::Ranges{} : kept;
    if (!artifact) {
      res.status = 200;
      res.set_content(stored.text, kJson);
    } else if (!StreamArtifact(service.artifacts(), *artifact, res)) {
      SendProblem(res, MakeProblem(Code::kInternal, "the result file " + artifact->file +
                                                        " is missing or damaged on the server"));
      return;
    }
    cacheable();
    // A Range request (a client resuming a large download): httplib cuts the body to the ranges
    // when the handler answers 206.
    if (!req.ranges.empty()) res.status = 206;
  }

  // What httplib does to a response as it writes it, limited: br is dropped and large bodies go
  // uncompressed (api/compression.hpp), and a Range header applies only to the 206 the result
  // route answers. httplib 0.11 slices any body by the request's ranges, whatever the status:
  // a Range header on GET /v1/jobs/{id} cut its JSON (with 200), and cut a 416 problem to nothing.
  static void BeforeWrite(const httplib::Request& req, const httplib::Response& res) {
    LimitCompression(req, res);
    auto& request = const_cast<httplib::Request&>(req);
    if (res.status != 206) request.ranges.clear();
    // httplib would gzip each range alone, under a Content-Range that counts unencoded bytes.
    if (res.status == 206) request.headers.erase("Accept-Encoding");
  }

  // RFC 9110 §14.1.2: each range is first-last (last open, or past the end: then the last byte)
  // or a suffix -n (httplib: first -1, second n). The satisfiable ones, clamped to the body (416
  // only when none is, §15.5.17).
  static httplib::Ranges SatisfiableRanges(const httplib::Ranges& ranges, std::int64_t size) {
    httplib::Ranges kept;
    for (auto r : ranges) {
      if (r.first < 0) {
        if (r.second > 0 && size > 0) kept.push_back(r);
        continue;
      }
      if (r.first >= size || (r.second >= 0 && r.second < r.first)) continue;
      if (r.second >= size) r.second = size - 1;
      kept.push_back(r);
    }
    return kept;
  }

  // GET /v1/jobs/{id}/result?table=<pointer>: that part of the result, as CSV when asked for.
  void SendTable(const httplib::Request& req, httplib::Response& res, const std::string& text) {
    for (const auto& [name, value] : req.params) {
      if (name != "table") {
        return SendProblem(res, MakeProblem(Code::kUnprocessable, "invalid query parameters",
                                            {{"/query/" + name, "is not a known parameter"}}));
      }
    }
    const std::string pointer = req.get_param_value("table");
    const json result = json::parse(text);
    json table;
    try {
      table = result.at(json::json_pointer(pointer));
    } catch (const json::exception&) {
      return SendProblem(res,
                         MakeProblem(Code::kUnprocessable, "no table at " + pointer,
                                     {{"/query/table", "is not a JSON pointer into the result"}}));
    }
    if (req.get_header_value("Accept").find("text/csv") == std::string::npos) {
      return SendJson(res, 200, table);
    }
    auto csv = jobs::TableToCsv(table);
    if (auto* error = std::get_if<jobs::CsvError>(&csv)) {
      return SendProblem(res, MakeProblem(Code::kUnprocessable, pointer + " " + error->message,
                                          {{"/query/table", error->message}}));
    }
    res.status = 200;
    res.set_header("Content-Disposition", "attachment; filename=\"table.csv\"");
    res.set_content(std::get<std::string>(csv), "text/csv; charset=utf-8");
  }

  void AddTeamRoutes();
  void PatchJob(const httplib::Request& req, httplib::Response& res, const std::string& id,
                const Principal& who);
  void Compare(const httplib::Request& req, httplib::Response& res, const Principal& who);
};

void HttpApi::Impl::AddTeamRoutes() {
  Add("PATCH", "/v1/jobs/{id}", Access::kWriter,
      [this](auto& req, auto& res, auto& m, auto& who) { PatchJob(req, res, m[0], who); });
  Add("GET", "/v1/jobs/{id}/request", Access::kReader,
      [this](auto&, auto& res, auto& m, auto& who) {
        const auto job = service.Get(m[0], who);
        if (!job) return NotFoundJob(res, m[0]);
        SendJson(res, 200, jobs::JobRequestJson(*job));
      });
  Add("GET", "/v1/compare", Access::kReader,
      [this](auto& req, auto& res, auto&, auto& who) { Compare(req, res, who); });
  Add("GET", "/v1/audit", Access::kAdmin, [this](auto& req, auto& res, auto&, auto& who) {
    int limit = 100;
    std::optional<std::int64_t> before;
    try {
      if (req.has_param("limit")) limit = std::stoi(req.get_param_value("limit"));
      if (req.has_param("before")) before = std::stoll(req.get_param_value("before"));
    } catch (const std::exception&) {
      limit = 0;
    }
    if (limit < 1 || limit > 1000) {
      return SendProblem(res, MakeProblem(Code::kUnprocessable, "invalid query parameters",
                                          {{"/query/limit", "must be an integer from 1 to 1000"}}));
    }
    json items = json::array();
    for (const auto& e : service.store().ListAudit(who.scope(), limit, before)) {
      items.push_back({{"seq", e.seq},
                       {"at", e.at},
                       {"actor", e.actor},
                       {"project", e.project},
                       {"action", e.action},
                       {"target", e.target},
                       {"detail", e.detail}});
    }
    SendJson(res, 200, {{"items", items}});
  });
  Add("GET", "/v1/whoami", Access::kReader, [](auto&, auto& res, auto&, auto& who) {
    SendJson(res, 200,
             {{"user", who.user},
              {"project", who.project ? json(*who.project) : json(nullptr)},
              {"role", jobs::RoleName(who.role)},
              {"token_id", who.token_id.empty() ? json(nullptr) : json(who.token_id)}});
  });
}

void HttpApi::Impl::PatchJob(const httplib::Request& req, httplib::Response& res,
                             const std::string& id, const Principal& who) {
  auto body = ReadJsonBody(req, res);
  if (!body) return;
  engine::FieldErrors errors;
  jobs::JobPatch patch;
  if (!body->is_object()) errors.push_back({"", "must be an object"});
  for (auto it = body->begin(); body->is_object() && it != body->end(); ++it) {
    const std::string key = it.key();
    const json& v = it.value();
    const std::string path = jobs::JsonPointerAppend("", key);
    if (key == "name" || key == "note") {
      const size_t max = key == "name" ? 200 : 4000;
      if (v.is_null()) {
        (key == "name" ? patch.name : patch.note) = std::optional<std::string>();
      } else if (!v.is_string() || v.get<std::string>().empty() ||
                 v.get<std::string>().size() > max) {
        errors.push_back(
            {path, "must be null or a string of 1 to " + std::to_string(max) + " characters"});
      } else {
        (key == "name" ? patch.name : patch.note) =
            std::optional<std::string>(v.get<std::string>());
      }
    } else if (key == "tags") {
      // The submission envelope's tag rules, so a tag patched in is one a POST would accept.
      auto parsed = jobs::ParseJobRequest({{"tags", v}}, service.kinds());
      const auto* problem = std::get_if<Problem>(&parsed);
      for (const auto& e : problem ? problem->errors : engine::FieldErrors{}) {
        if (e.path.rfind("/tags", 0) == 0) errors.push_back(e);
      }
      if (v.is_array()) {
        patch.tags.emplace();
        for (const auto& t : v) {
          if (t.is_string()) patch.tags->push_back(t.get<std::string>());
        }
      }
    } else if (key == "spec" || key == "result" || key == "kind") {
      errors.push_back({path, "is immutable; submit a new job instead"});
    } else {
      errors.push_back({path, "is not a field that can be edited (name, tags, note)"});
    }
  }
  if (!errors.empty()) {
    return SendProblem(
        res, MakeProblem(Code::kUnprocessable,
                         std::to_string(errors.size()) + " field(s) failed validation; see errors",
                         errors));
  }
  std::optional<std::int64_t> if_version;
  if (req.has_header("If-Match")) {
    const std::string tag = req.get_header_value("If-Match");
    const std::string prefix = "\"" + id + ".";
    if (tag.rfind(prefix, 0) != 0 || tag.size() < prefix.size() + 2 || tag.back() != '"') {
      if_version = -1;  // not this job's ETag: never matches
    } else {
      try {
        if_version = std::stoll(tag.substr(prefix.size(), tag.size() - prefix.size() - 1));
      } catch (const std::exception&) {
        if_version = -1;
      }
    }
  }
  const auto out = service.Update(id, patch, if_version, who);
  using S = jobs::PatchOutcome::Status;
  if (out.status == S::kNotFound) return NotFoundJob(res, id);
  if (out.status == S::kForbidden) return NotOwner(res, id, who);
  if (out.status == S::kPreconditionFailed) {
    res.set_header("ETag", "\"" + id + "." + std::to_string(out.job->version) + "\"");
    return SendProblem(res,
                       MakeProblem(Code::kPreconditionFailed,
                                   "job " + id +
                                       " changed since the ETag in If-Match; "
                                       "GET it again and reapply the edit",
                                   {{"/headers/If-Match", "does not match the current ETag"}}));
  }
  SendJob(res, 200, *out.job);
}

void HttpApi::Impl::Compare(const httplib::Request& req, httplib::Response& res,
                            const Principal& who) {
  std::vector<std::string> ids;
  const std::string list = req.get_param_value("ids");
  for (size_t start = 0; start <= list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    ids.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  const bool valid_ids = std::all_of(ids.begin(), ids.end(), [](const std::string& id) {
    return !id.empty() && id.size() <= 64 && jobs::IsValidName(id);
  });
  if (req.get_param_value_count("ids") != 1 || ids.size() < 2 || ids.size() > 10 || !valid_ids ||
      req.params.size() != 1) {
    return SendProblem(
        res, MakeProblem(Code::kUnprocessable, "invalid query parameters",
                         {{"/query/ids", "must be 2 to 10 job ids separated by commas"}}));
  }
  std::vector<jobs::JobRecord> jobs_found;
  std::vector<std::optional<json>> results;
  for (const auto& id : ids) {
    auto job = service.Get(id, who);
    if (!job) return NotFoundJob(res, id);
    const auto result =
        job->state == jobs::JobState::kSucceeded ? service.Result(id, who) : std::nullopt;
    results.push_back(result ? std::optional<json>(json::parse(*result)) : std::nullopt);
    jobs_found.push_back(std::move(*job));
  }
  SendJson(res, 200, jobs::CompareJobs(jobs_found, results));
}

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
