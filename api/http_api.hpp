// HTTP API v1 over the job service. Handlers are thin: parse, call one JobService function,
// serialise. Errors are RFC 9457 application/problem+json. Routing is ours (not httplib's) so that
// 404 and 405 are told apart and metrics are labelled by route template.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "jobs/queue/service.hpp"

namespace cablessail::api {

struct ApiOptions {
  size_t max_body_bytes = 1 << 20;
  // Connections served at once: each holds a thread (started on demand) while open.
  int http_threads = 4096;
  int listen_backlog = 1024;     // connections the kernel queues before they are accepted
  int read_timeout_s = 5;        // longest pause between two reads of one request
  int keep_alive_timeout_s = 5;  // an idle keep-alive connection is closed after this
  // A request's line and headers must arrive within this (a TLS handshake too, before them).
  double head_timeout_s = 10;
  // Connections waiting for or reading a request head; past this the oldest are closed first.
  size_t max_pending_heads = 1024;
  // Off: every request is jobs::Principal::Local() (allowed only on loopback; see server/config).
  bool auth_required = false;
  double auth_cache_s = 1.0;  // how long a verified token is trusted before it is re-read
  bool metrics_open = false;  // with auth: /metrics without a token
  // The Host values answered (DNS rebinding guard, api/request_checks.hpp); others get 421. Empty:
  // localhost, 127.0.0.1, [::1] and the bind address with the bound port, or with auth required
  // any Host. An entry without a port matches that name on any port.
  std::vector<std::string> allowed_hosts;
  double submit_rate_per_s = 10.0, submit_burst = 100.0;            // per token; rate 0 = unlimited
  double sweep_submit_rate_per_s = 0.2, sweep_submit_burst = 10.0;  // sweeps (and extensions)
  std::string tls_cert, tls_key;                                    // both set: serve HTTPS
  std::string web_root;  // the dashboard's built files, served at / (api/static_assets.hpp)
};

class HttpApi {
 public:
  HttpApi(jobs::JobService& service, ApiOptions options);
  ~HttpApi();
  // Binds; port 0 picks a free port. Returns the bound port, or -1.
  int Bind(const std::string& host, int port);
  // Serves until Stop(). Blocks.
  bool Listen();
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The OpenAPI 3.1 document of the API, built from the kinds' schemas.
nlohmann::json BuildOpenApi(const jobs::KindRegistry& kinds);

}  // namespace cablessail::api
