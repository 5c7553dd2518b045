// Status codes of the service core and the RFC 9457 problem object they become at the edge.
// The core returns Status/Problem values; only api/ and the CLI turn them into HTTP or exit codes.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::jobs {

using nlohmann::json;

// When a code is added, extend HttpStatus() below (the one code → HTTP table).
enum class Code {
  kOk,
  kBadRequest,          // malformed JSON or envelope that is not JSON at all
  kUnauthorized,        // no valid credentials (401, with WWW-Authenticate)
  kForbidden,           // the role does not allow it, or a browser could have forged the request
  kNotFound,            // unknown id, kind or route (also: another project's job)
  kMethodNotAllowed,    // route exists, method does not
  kConflict,            // state does not allow the operation
  kPreconditionFailed,  // If-Match did not match the current ETag
  kTooManyRequests,     // rate limit (with Retry-After)
  kPayloadTooLarge,
  kUriTooLong,
  kUnsupportedMediaType,
  kHeadersTooLarge,
  kRangeNotSatisfiable,  // a Range header outside the result's bytes
  kUnprocessable,        // well-formed but violates the schema or a rule
  kUnavailable,          // shutting down, or the database cannot be written for now
  kInsufficientStorage,  // the database's disk is full: retry later
  kInternal,
};

int HttpStatus(Code code);
// The code whose HTTP status is `status`; kInternal when none is.
Code CodeForHttpStatus(int status);

struct Problem {
  Code code = Code::kInternal;
  std::string title;
  std::string detail;
  engine::FieldErrors errors;  // JSON pointers into the request
  std::string reason;          // for job errors: invalid_spec | error | timeout | worker_lost | ...

  // RFC 9457 body: type, title, status, detail, errors[] {path, message}, and reason if set.
  json ToJson() const;
  static Problem FromJson(const json& j);
};

Problem MakeProblem(Code code, std::string detail, engine::FieldErrors errors = {});

// A job whose result is larger than the server stores fails once with this (reason
// result_too_large), wherever it ran.
Problem ResultTooLarge(std::size_t bytes, std::size_t limit);

}  // namespace cablessail::jobs
