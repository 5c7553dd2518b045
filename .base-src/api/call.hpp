// What a handler gets: one request, its response, its path parameters, who asks and (for a route
// that takes one) the JSON body, plus the few things every handler shares (ApiContext).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/http_api.hpp"
#include "jobs/core/principal.hpp"
#include "jobs/queue/service.hpp"

// After the jobs headers: httplib.h includes <resolv.h>, whose `_res` macro breaks Eigen's headers
// read after it.
#include <httplib.h>

namespace cablessail::api {

class RequestMetrics;

// One per server, shared by every request.
struct ApiContext {
  jobs::JobService& service;
  const ApiOptions& options;
  const nlohmann::json& openapi;
  const RequestMetrics& requests;
};

// One request as a handler sees it, after the middleware chain (api/middleware.hpp) passed it.
struct Call {
  const ApiContext& api;
  const httplib::Request& req;
  httplib::Response& res;
  std::vector<std::string> params;  // path parameters in route order ({id}, {kind})
  jobs::Principal who;
  nlohmann::json body;  // the parsed body, for routes that take JSON (null otherwise)

  jobs::JobService& service() const { return api.service; }
  const std::string& param(size_t i) const { return params.at(i); }
};

using Handler = void (*)(Call& call);

}  // namespace cablessail::api
