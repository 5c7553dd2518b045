// The server: httplib wired to one dispatch (clean text → route table → middleware chain →
// handler), httplib's own errors turned into problems, and every request counted once.
#include "api/http_api.hpp"

#include <httplib.h>

#include <chrono>

#include "api/compression.hpp"
#include "api/elastic_pool.hpp"
#include "api/guarded_server.hpp"
#include "api/http_problem.hpp"
#include "api/middleware.hpp"
#include "api/request_checks.hpp"
#include "api/request_metrics.hpp"
#include "api/router.hpp"
#include "api/static_assets.hpp"
#include "jobs/auth/auth.hpp"

namespace cablessail::api {

namespace {

// What httplib does to a response as it writes it, limited: br is dropped and large bodies go
// uncompressed (api/compression.hpp), and a Range header applies only to the 206 the result
// route answers. httplib 0.11 slices any body by the request's ranges, whatever the status:
// a Range header on GET /v1/jobs/{id} cut its JSON (with 200), and cut a 416 problem to nothing.
void BeforeWrite(const httplib::Request& req, httplib::Response& res) {
  LimitCompression(req, res);
  auto& request = const_cast<httplib::Request&>(req);
  if (res.status != 206) request.ranges.clear();
  // httplib would gzip each range alone, under a Content-Range that counts unencoded bytes.
  if (res.status == 206) request.headers.erase("Accept-Encoding");
  MarkEncodedRepresentation(req, res);
}

}  // namespace

struct HttpApi::Impl {
  ApiOptions options;
  HeadRegistry heads;  // before the server, whose connections it lists
  std::unique_ptr<httplib::Server> server_owner;
  httplib::Server& server;
  socket_t listen_socket = INVALID_SOCKET;
  json openapi;
  RequestMetrics requests;
  ApiContext context;
  Router router;
  jobs::Authenticator authenticator;
  Middleware middleware;
  StaticAssets dashboard;                  // answers GET / and its files after the routes
  std::vector<std::string> allowed_hosts;  // set by Bind (it knows the port); empty: any Host

  Impl(jobs::JobService& service, ApiOptions o)
      : options(std::move(o)),
        heads(options.max_pending_heads),
        server_owner(MakeGuardedServer(options, heads)),
        server(*server_owner),
        openapi(BuildOpenApi(service.kinds())),
        context{service, options, openapi, requests},
        authenticator(service.store(), options.auth_cache_s),
        middleware(options, authenticator),
        dashboard(options.web_root) {
    AddRoutes(router);
    Configure();
    AddDispatch();
    AddErrorHandlers();
  }

  void Configure() {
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
  }

  HttpProblem BodyTooLarge() const {
    return MakeHttpProblem(HttpCode::kPayloadTooLarge, "the request body exceeds the limit of " +
                                                           std::to_string(options.max_body_bytes) +
                                                           " bytes");
  }

  void AddDispatch() {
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
        SendProblem(res, BodyTooLarge());
        requests.Observe("unmatched", MethodLabel(req.method), res.status);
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
    server.Get(".*", dispatch);
    server.Options(".*", dispatch);
    server.Post(".*", dispatch_with_body);
    server.Put(".*", dispatch_with_body);
    server.Patch(".*", dispatch_with_body);
    server.Delete(".*", dispatch_with_body);
  }

  void AddErrorHandlers() {
    // httplib's own errors (413, 414, 400 on a broken request line) become problems too.
    server.set_error_handler(httplib::Server::HandlerWithResponse(
        [this](const httplib::Request& req, httplib::Response& res) {
          if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
          const int status = res.status;
          std::string detail = "the server could not handle the request";
          if (status == 414) {
            detail = "the request line is longer than this server reads";
          } else if (status == 400) {
            detail = "the HTTP request is malformed";
          } else if (status == 404) {
            detail = "no such route";
          }
          const json body =
              status == 413 ? BodyTooLarge().ToJson() : ProblemJsonForStatus(status, detail);
          SendProblemJson(res, status, body);
          requests.Observe("unmatched", MethodLabel(req.method), status);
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
          SendProblem(res, jobs::MakeProblem(jobs::Code::kInternal, "internal error: " + what));
        });
  }

  void Dispatch(const httplib::Request& req, httplib::Response& res) {
    const auto start = std::chrono::steady_clock::now();
    std::string route_name = "unmatched";
    try {
      route_name = Route(req, res);
    } catch (const jobs::SqliteError& e) {
      // The store could not write: nothing was changed, so the client may simply retry.
      res.set_header("Retry-After", "5");
      SendProblem(res,
                  e.disk_full()
                      ? jobs::MakeProblem(jobs::Code::kInsufficientStorage,
                                          "the database's disk is full; nothing was stored. "
                                          "Retry later")
                      : jobs::MakeProblem(jobs::Code::kUnavailable,
                                          std::string("the database cannot be written now (") +
                                              e.what() + "); nothing was stored. Retry later"));
    } catch (const std::exception& e) {
      SendProblem(res, jobs::MakeProblem(jobs::Code::kInternal,
                                         std::string("internal error: ") + e.what()));
    }
    const double elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    requests.Observe(route_name, MethodLabel(req.method), res.status, elapsed_s);
  }

  // Clean text, then the route table, the middleware chain and the handler; returns the route's
  // name (the metrics label).
  std::string Route(const httplib::Request& req, httplib::Response& res) {
    if (const auto field = FirstUncleanField(req); !field.empty()) {
      SendProblem(res,
                  jobs::MakeProblem(jobs::Code::kBadRequest,
                                    "the request's " + field.substr(1) +
                                        " is not valid UTF-8 or contains control characters",
                                    {{field, "must be valid UTF-8 without control characters"}}));
      return "unmatched";
    }
    if (const auto host = req.get_header_value("Host"); !IsAllowedHost(allowed_hosts, host)) {
      SendProblem(res, MakeHttpProblem(HttpCode::kMisdirectedRequest,
                                       "this server does not answer for Host '" + host +
                                           "' (its names are set with --allowed-hosts)",
                                       {{"/headers/Host", "is not one of --allowed-hosts"}}));
      return "unmatched";
    }
    auto match = router.Find(req.method, req.path);
    if (match.route != nullptr) {
      Call call{context, req, res, std::move(match.params), {}, nullptr};
      if (middleware.Run(*match.route, call)) match.route->handler(call);
      return match.route->name;
    }
    if (!match.allow.empty()) {
      res.set_header("Allow", match.allow);
      SendProblem(res, MakeHttpProblem(HttpCode::kMethodNotAllowed,
                                       MethodLabel(req.method) + " is not allowed on " + req.path +
                                           "; allowed: " + match.allow));
    } else if (dashboard.Serve(req, res)) {
      return "dashboard";
    } else {
      SendProblem(res, jobs::MakeProblem(jobs::Code::kNotFound, "no route " + req.path));
    }
    return "unmatched";
  }
};

HttpApi::HttpApi(jobs::JobService& service, ApiOptions options)
    : impl_(std::make_unique<Impl>(service, std::move(options))) {}
HttpApi::~HttpApi() = default;

int HttpApi::Bind(const std::string& host, int port) {
  const int bound = port == 0 ? impl_->server.bind_to_any_port(host)
                              : (impl_->server.bind_to_port(host, port) ? port : -1);
  // listen() again on a listening socket only changes its backlog (Linux, BSD).
  if (bound > 0 && impl_->listen_socket != INVALID_SOCKET) {
    ::listen(impl_->listen_socket, impl_->options.listen_backlog);
  }
  if (bound > 0) {
    impl_->allowed_hosts =
        AllowedHosts(impl_->options.allowed_hosts, impl_->options.auth_required, host, bound);
  }
  return bound;
}
bool HttpApi::Listen() { return impl_->server.listen_after_bind(); }
void HttpApi::Stop() {
  impl_->server.stop();
  impl_->heads.StopAll();  // connections waiting for a request leave now, not after keep-alive
}

}  // namespace cablessail::api
