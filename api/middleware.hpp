// The chain every matched route runs through before its handler, applied in one place
// (HttpApi's dispatch) and in this order; a step that answers stops the chain:
//   1. identity     the bearer token → a Principal (401 for a token that is not valid or revoked;
//                   with auth off, or on an open route, every caller is Principal::Local())
//   2. cross-site   a state-changing request needs a JSON body, X-Requested-With or a token
//                   guard       (403, or 415 for another media type)
//   3. access       a caller without a token → 401; a role below the route's → 403
//   4. rate limit   routes flagged kRateLimited: the token's submission bucket (429, Retry-After);
//                   kSweepRateLimited: its sweep submission bucket
//   5. body         routes flagged kJsonBody: JSON media type (415) and JSON text (400), parsed
//                   into Call::body
// The byte limit on bodies (413, --max-body-bytes) holds before any of this: it is enforced while
// the body is read, before the request is routed (api/http_api.cpp), and httplib refuses an
// oversized Content-Length before calling us at all.
// Identity resolves a token before the guard, but a caller without one is refused only after it,
// so a forged cross-site request is told it was refused as one (403) whether or not auth is on.
#pragma once

#include "api/router.hpp"
#include "jobs/auth/auth.hpp"

namespace cablessail::api {

class Middleware {
 public:
  Middleware(const ApiOptions& options, jobs::Authenticator& authenticator)
      : options_(options),
        authenticator_(authenticator),
        submit_limiter_(options.submit_rate_per_s, options.submit_burst),
        sweep_limiter_(options.sweep_submit_rate_per_s, options.sweep_submit_burst) {}

  // Runs the chain for `route`; true when the handler may run (call.who and call.body are set).
  bool Run(const Route& route, Call& call);

 private:
  enum class Identity { kLocal, kToken, kAnonymous };
  // 1. Sets call.who; false after answering 401.
  bool Identify(const Route& route, Call& call, Identity& identity);
  // 2.
  static bool PassesForgeryGuard(Call& call);
  // 3.
  static bool Permits(const Route& route, Call& call, Identity identity);
  // 4.
  bool WithinRate(const Route& route, Call& call);
  // 5.
  static bool ReadJsonBody(Call& call);

  const ApiOptions& options_;
  jobs::Authenticator& authenticator_;
  jobs::RateLimiter submit_limiter_;
  jobs::RateLimiter sweep_limiter_;  // routes flagged kSweepRateLimited
};

}  // namespace cablessail::api
