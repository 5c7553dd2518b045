// The outcomes the service core can refuse a request or fail a job with, and the RFC 9457 problem
// object they are stored and reported as. Problems only a transport raises (authentication,
// routing, media types, ranges, rates, body sizes) live at the edge (api/http_problem.hpp).
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::jobs {

using nlohmann::json;

// When a code is added, add its row to the table in problem.cpp.
enum class Code {
  kBadRequest,           // malformed JSON or envelope that is not JSON at all
  kForbidden,            // the role does not allow it, or a browser could have forged the request
  kNotFound,             // unknown id or kind (also: another project's job)
  kConflict,             // state does not allow the operation
  kUnprocessable,        // well-formed but violates the schema or a rule
  kTooManyRequests,      // over a limit that clears with time (Problem::retry_after_s)
  kUnavailable,          // shutting down, or the database cannot be written for now
  kInsufficientStorage,  // the database's disk is full: retry later
  kInternal,
};

// The problem's RFC 9457 `status` member as a stored job error carries it (the Slurm ingest and
// the CLI read it back); the edge answers with the same number (api::HttpStatus).
int StoredStatus(Code code);
// The problem type's slug ("validation-error": urn:cablessail:problem:<slug>) and default title.
const char* Slug(Code code);
const char* DefaultTitle(Code code);

struct Problem {
  Code code = Code::kInternal;
  std::string title;
  std::string detail;
  engine::FieldErrors errors;  // JSON pointers into the request
  std::string reason;          // for job errors: invalid_spec | error | timeout | worker_lost | ...
  int retry_after_s = 0;       // > 0: answered with Retry-After (not part of the body)

  // RFC 9457 body: type, title, status, detail, errors[] {path, message}, and reason if set.
  json ToJson() const;
  // A stored problem back; a status no core code has reads as kInternal.
  static Problem FromJson(const json& j);
};

// The RFC 9457 body of a problem type: type, title, status, detail, errors[] (and reason if set).
json ProblemJson(const char* slug, const std::string& title, int status, const std::string& detail,
                 const engine::FieldErrors& errors, const std::string& reason = "");

Problem MakeProblem(Code code, std::string detail, engine::FieldErrors errors = {});

// A job whose result is larger than the server stores fails once with this (reason
// result_too_large), wherever it ran.
Problem ResultTooLarge(std::size_t bytes, std::size_t limit);

}  // namespace cablessail::jobs
