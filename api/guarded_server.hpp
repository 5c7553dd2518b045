// The httplib server (plain or TLS) whose connections are served through api/head_guard.hpp: a
// deadline for every request head and a cap on unfinished heads, oldest dropped first.
#pragma once

// First: it reads Eigen, whose headers httplib's <resolv.h> (`_res`) breaks.
#include "api/http_api.hpp"
// After it:
#include <httplib.h>

#include <memory>

#include "api/head_guard.hpp"

namespace cablessail::api {

// Throws when the TLS certificate or key cannot be used. `registry` outlives the server.
std::unique_ptr<httplib::Server> MakeGuardedServer(const ApiOptions& options,
                                                   HeadRegistry& registry);

}  // namespace cablessail::api
