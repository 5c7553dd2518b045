// Problems as HTTP answers them: the core's (jobs::Problem, whose codes the service decides) and
// the ones only HTTP has (credentials, routing, media types, ranges, rates, body and URI sizes).
// HttpStatus() is the one problem → status mapping the server answers with.
#pragma once

#include <string>

#include "jobs/core/problem.hpp"

namespace httplib {
struct Response;
}  // namespace httplib

namespace cablessail::api {

using nlohmann::json;

inline constexpr const char* kJson = "application/json";
inline constexpr const char* kProblemJson = "application/problem+json";

// When a code is added, add its row to the table in http_problem.cpp.
enum class HttpCode {
  kUnauthorized,          // no valid credentials (401, with WWW-Authenticate)
  kMethodNotAllowed,      // route exists, method does not (405, with Allow)
  kPreconditionFailed,    // If-Match did not match the current ETag
  kTooManyRequests,       // rate limit (with Retry-After)
  kPayloadTooLarge,       // body over --max-body-bytes
  kUriTooLong,            // request line longer than httplib reads
  kUnsupportedMediaType,  // a body that is not JSON
  kHeadersTooLarge,
  kRangeNotSatisfiable,  // a Range header outside the result's bytes
};

// A problem of the edge: the same RFC 9457 body as a core problem, under its own code.
struct HttpProblem {
  HttpCode code;
  std::string detail;
  engine::FieldErrors errors;
  json ToJson() const;
};

HttpProblem MakeHttpProblem(HttpCode code, std::string detail, engine::FieldErrors errors = {});

// The status each problem is answered with. A core problem's is the `status` member it is stored
// with (jobs::StoredStatus), so a job's error reads the same in the store and on the wire.
int HttpStatus(jobs::Code code);
int HttpStatus(HttpCode code);

// httplib's own refusals (400, 404, 413, 414, 431, ...) as problem bodies: the problem type of that
// status (the internal one for a status no problem type has).
json ProblemJsonForStatus(int status, const std::string& detail);

// The problem as application/problem+json with its status. Details may quote the client's bytes;
// bad UTF-8 is replaced, never a reason to throw.
void SendProblem(httplib::Response& res, const jobs::Problem& p);
void SendProblem(httplib::Response& res, const HttpProblem& p);
void SendProblemJson(httplib::Response& res, int status, const json& body);
void SendJson(httplib::Response& res, int status, const json& body);

}  // namespace cablessail::api
