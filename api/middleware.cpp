#include "api/middleware.hpp"

#include <strings.h>

#include <cmath>

#include "api/http_problem.hpp"
#include "api/request_checks.hpp"

namespace cablessail::api {
namespace {

const char* const kAuthWhy[] = {
    "send Authorization: Bearer <token> (create one with `cablessail token create`)",
    "the bearer token is not valid", "the bearer token has been revoked"};

// Problems never echo the presented token.
void Unauthorized(httplib::Response& res, jobs::AuthError error) {
  res.set_header("WWW-Authenticate", "Bearer realm=\"cablessail\"");
  SendProblem(res, MakeHttpProblem(HttpCode::kUnauthorized, kAuthWhy[static_cast<int>(error)]));
}

jobs::Role NeededRole(Access access) {
  return access == Access::kAdmin    ? jobs::Role::kAdmin
         : access == Access::kWriter ? jobs::Role::kWriter
                                     : jobs::Role::kReader;
}

}  // namespace

bool Middleware::Run(const Route& route, Call& call) {
  Identity identity = Identity::kAnonymous;
  if (!Identify(route, call, identity)) return false;
  if (ChangesState(call.req.method) && !PassesForgeryGuard(call)) return false;
  if (!Permits(route, call, identity)) return false;
  if ((route.flags & (kRateLimited | kSweepRateLimited)) && !WithinRate(route, call)) return false;
  if ((route.flags & kJsonBody) && !ReadJsonBody(call)) return false;
  return true;
}

bool Middleware::Identify(const Route& route, Call& call, Identity& identity) {
  if (!options_.auth_required || route.access == Access::kOpen ||
      (route.access == Access::kMetrics && options_.metrics_open)) {
    call.who = jobs::Principal::Local();
    identity = Identity::kLocal;
    return true;
  }
  if (!call.req.has_header("Authorization")) {
    identity = Identity::kAnonymous;  // refused after the guard (Permits)
    return true;
  }
  const std::string header = call.req.get_header_value("Authorization");
  std::string token;
  if (header.size() > 7 && strncasecmp(header.c_str(), "Bearer ", 7) == 0) {
    token = header.substr(7);
  }
  const auto outcome = authenticator_.Authenticate(token);
  if (const auto* error = std::get_if<jobs::AuthError>(&outcome)) {
    Unauthorized(call.res, *error);
    return false;
  }
  call.who = std::get<jobs::Principal>(outcome);
  identity = Identity::kToken;
  return true;
}

// A browser sends a cross-site form or a no-cors fetch with a "simple" content type and no
// custom header, and only those need no CORS preflight (which this server never grants). So a
// state-changing request must carry a JSON body, an X-Requested-With header or a bearer token
// (a browser never attaches one by itself, so such a request cannot be forged cross-site).
bool Middleware::PassesForgeryGuard(Call& call) {
  const auto& req = call.req;
  const std::string type = req.get_header_value("Content-Type");
  if (IsJsonMediaType(type) || req.has_header("X-Requested-With") ||
      req.has_header("Authorization"))
    return true;
  if (!type.empty()) {
    SendProblem(call.res, MakeHttpProblem(HttpCode::kUnsupportedMediaType,
                                          "send the body as JSON with Content-Type: "
                                          "application/json (got '" +
                                              type + "')",
                                          {{"/headers/Content-Type", "must be application/json"}}));
  } else {
    SendProblem(call.res,
                jobs::MakeProblem(jobs::Code::kForbidden,
                                  "a " + req.method +
                                      " without a JSON body needs an "
                                      "X-Requested-With header (cross-site request guard)",
                                  {{"/headers/X-Requested-With", "is required"}}));
  }
  return false;
}

bool Middleware::Permits(const Route& route, Call& call, Identity identity) {
  if (identity == Identity::kLocal) return true;
  if (identity == Identity::kAnonymous) {
    Unauthorized(call.res, jobs::AuthError::kMissing);
    return false;
  }
  const jobs::Role need = NeededRole(route.access);
  if (call.who.Has(need)) return true;
  SendProblem(call.res,
              jobs::MakeProblem(jobs::Code::kForbidden,
                                std::string(call.req.method) + " " + route.name + " needs the " +
                                    jobs::RoleName(need) + " role; this token is " +
                                    jobs::RoleName(call.who.role)));
  return false;
}

bool Middleware::WithinRate(const Route& route, Call& call) {
  if (call.who.token_id.empty()) return true;
  const bool sweep = (route.flags & kSweepRateLimited) != 0;
  const double wait_s = (sweep ? sweep_limiter_ : submit_limiter_).Take(call.who.token_id);
  if (wait_s <= 0) return true;
  call.res.set_header("Retry-After", std::to_string(static_cast<int>(std::ceil(wait_s))));
  const std::string limit = sweep ? FormatNumber(options_.sweep_submit_rate_per_s) +
                                        " sweeps/s (burst " +
                                        FormatNumber(options_.sweep_submit_burst) +
                                        "; --sweep-submit-rate-per-s, --sweep-submit-burst)"
                                  : FormatNumber(options_.submit_rate_per_s) + " jobs/s (burst " +
                                        FormatNumber(options_.submit_burst) + ")";
  SendProblem(call.res, MakeHttpProblem(HttpCode::kTooManyRequests,
                                        "this token submits faster than its limit of " + limit));
  return false;
}

bool Middleware::ReadJsonBody(Call& call) {
  const std::string type = call.req.get_header_value("Content-Type");
  if (!IsJsonMediaType(type)) {
    SendProblem(call.res,
                MakeHttpProblem(HttpCode::kUnsupportedMediaType,
                                "send the body as JSON with Content-Type: application/json "
                                "(got '" +
                                    type + "')"));
    return false;
  }
  try {
    call.body = nlohmann::json::parse(call.req.body);
    return true;
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e999
    SendProblem(call.res,
                jobs::MakeProblem(jobs::Code::kBadRequest,
                                  std::string("the body is not valid JSON: ") + e.what()));
    return false;
  }
}

}  // namespace cablessail::api
