// The route table: method + path template → handler, who may call it and what the middleware
// chain does for it. Matching tells 404 (no route has the path) from 405 (routes have it, with
// other methods: their Allow list). Templates are literal segments and "{name}" segments, which
// match one segment of [A-Za-z0-9_-]{1,64}.
#pragma once

#include <string>
#include <vector>

#include "api/call.hpp"

namespace cablessail::api {

// Who may call a route: anyone, /metrics (open by flag), or a token of at least this role.
enum class Access { kOpen, kMetrics, kReader, kWriter, kAdmin };

// What the middleware chain does on a route besides identity, guard and access.
enum RouteFlags : unsigned {
  kNoFlags = 0,
  kJsonBody = 1u << 0,     // the body must be JSON; it is parsed into Call::body
  kRateLimited = 1u << 1,  // counts against the token's submission rate
  // counts against the token's sweep submission rate (a bucket of its own: one sweep is many jobs)
  kSweepRateLimited = 1u << 2,
};

struct Route {
  std::string method, name;           // name: the template, also the metrics label
  std::vector<std::string> segments;  // the template split at '/'
  Access access;
  unsigned flags;
  Handler handler;
};

class Router {
 public:
  void Add(std::string method, std::string path_template, Access access, Handler handler,
           unsigned flags = kNoFlags);

  struct Match {
    const Route* route = nullptr;     // null: no route for this method and path
    std::vector<std::string> params;  // of the matched route
    std::string allow;                // no route for the method, but for others: "GET, HEAD"
  };
  // HEAD matches a GET route (httplib drops the body when writing the response).
  Match Find(const std::string& method, const std::string& path) const;

  const std::vector<Route>& routes() const { return routes_; }

 private:
  std::vector<Route> routes_;
};

// The API's routes (api/routes.cpp).
void AddRoutes(Router& router);

}  // namespace cablessail::api
