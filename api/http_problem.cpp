#include "api/http_problem.hpp"

#include <httplib.h>

#include <iterator>

namespace cablessail::api {
namespace {

struct HttpCodeInfo {
  HttpCode code;
  int status;
  const char* slug;
  const char* title;
};

// The single table of HTTP's own problem types (the core's are in jobs/core/problem.cpp).
constexpr HttpCodeInfo kHttpCodes[] = {
    {HttpCode::kUnauthorized, 401, "unauthorized", "Authentication required"},
    {HttpCode::kMethodNotAllowed, 405, "method-not-allowed", "Method not allowed"},
    {HttpCode::kPreconditionFailed, 412, "precondition-failed", "Precondition failed"},
    {HttpCode::kTooManyRequests, 429, "too-many-requests", "Too many requests"},
    {HttpCode::kPayloadTooLarge, 413, "payload-too-large", "Request body too large"},
    {HttpCode::kUriTooLong, 414, "uri-too-long", "Request URI too long"},
    {HttpCode::kUnsupportedMediaType, 415, "unsupported-media-type", "Unsupported media type"},
    {HttpCode::kHeadersTooLarge, 431, "headers-too-large", "Request headers too large"},
    {HttpCode::kRangeNotSatisfiable, 416, "range-not-satisfiable", "Range not satisfiable"},
    {HttpCode::kMisdirectedRequest, 421, "misdirected-request", "Misdirected request"},
};

const HttpCodeInfo& Info(HttpCode code) {
  for (const auto& info : kHttpCodes) {
    if (info.code == code) return info;
  }
  return kHttpCodes[0];
}

constexpr jobs::Code kCoreCodes[] = {
    jobs::Code::kBadRequest,
    jobs::Code::kForbidden,
    jobs::Code::kNotFound,
    jobs::Code::kConflict,
    jobs::Code::kUnprocessable,
    jobs::Code::kUnavailable,
    jobs::Code::kInsufficientStorage,
    jobs::Code::kInternal,
};

}  // namespace

int HttpStatus(jobs::Code code) { return jobs::StoredStatus(code); }
int HttpStatus(HttpCode code) { return Info(code).status; }

json HttpProblem::ToJson() const {
  const auto& info = Info(code);
  return jobs::ProblemJson(info.slug, info.title, info.status, detail, errors);
}

HttpProblem MakeHttpProblem(HttpCode code, std::string detail, engine::FieldErrors errors) {
  return {code, std::move(detail), std::move(errors)};
}

json ProblemJsonForStatus(int status, const std::string& detail) {
  for (const auto& info : kHttpCodes) {
    if (info.status == status) return MakeHttpProblem(info.code, detail).ToJson();
  }
  for (const auto code : kCoreCodes) {
    if (jobs::StoredStatus(code) == status) return jobs::MakeProblem(code, detail).ToJson();
  }
  return jobs::MakeProblem(jobs::Code::kInternal, detail).ToJson();
}

void SendProblemJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), kProblemJson);
}

void SendProblem(httplib::Response& res, const jobs::Problem& p) {
  if (p.retry_after_s > 0) res.set_header("Retry-After", std::to_string(p.retry_after_s));
  SendProblemJson(res, HttpStatus(p.code), p.ToJson());
}

void SendProblem(httplib::Response& res, const HttpProblem& p) {
  SendProblemJson(res, HttpStatus(p.code), p.ToJson());
}

void SendJson(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(), kJson);
}

}  // namespace cablessail::api
