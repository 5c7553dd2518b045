#include "jobs/core/problem.hpp"

namespace cablessail::jobs {
namespace {

struct CodeInfo {
  Code code;
  int http;
  const char* slug;
  const char* title;
};

// The single code → HTTP table. Add a row when Code grows.
constexpr CodeInfo kCodes[] = {
    {Code::kOk, 200, "ok", "OK"},
    {Code::kBadRequest, 400, "bad-request", "Malformed request"},
    {Code::kUnauthorized, 401, "unauthorized", "Authentication required"},
    {Code::kForbidden, 403, "forbidden", "Not allowed for this role"},
    {Code::kNotFound, 404, "not-found", "Not found"},
    {Code::kMethodNotAllowed, 405, "method-not-allowed", "Method not allowed"},
    {Code::kConflict, 409, "conflict", "Conflict with the resource's state"},
    {Code::kPreconditionFailed, 412, "precondition-failed", "Precondition failed"},
    {Code::kTooManyRequests, 429, "too-many-requests", "Too many requests"},
    {Code::kPayloadTooLarge, 413, "payload-too-large", "Request body too large"},
    {Code::kUriTooLong, 414, "uri-too-long", "Request URI too long"},
    {Code::kUnsupportedMediaType, 415, "unsupported-media-type", "Unsupported media type"},
    {Code::kHeadersTooLarge, 431, "headers-too-large", "Request headers too large"},
    {Code::kRangeNotSatisfiable, 416, "range-not-satisfiable", "Range not satisfiable"},
    {Code::kUnprocessable, 422, "validation-error", "Request failed validation"},
    {Code::kUnavailable, 503, "unavailable", "Service unavailable"},
    {Code::kInsufficientStorage, 507, "insufficient-storage", "Insufficient storage"},
    {Code::kInternal, 500, "internal", "Internal error"},
};

const CodeInfo& Info(Code code) {
  for (const auto& info : kCodes) {
    if (info.code == code) return info;
  }
  return kCodes[std::size(kCodes) - 1];
}

}  // namespace

int HttpStatus(Code code) { return Info(code).http; }

Code CodeForHttpStatus(int status) {
  for (const auto& info : kCodes) {
    if (info.http == status) return info.code;
  }
  return Code::kInternal;
}

json Problem::ToJson() const {
  const auto& info = Info(code);
  json j = {{"type", std::string("urn:cablessail:problem:") + info.slug},
            {"title", title.empty() ? info.title : title},
            {"status", info.http},
            {"detail", detail},
            {"errors", json::array()}};
  for (const auto& e : errors) j["errors"].push_back({{"path", e.path}, {"message", e.message}});
  if (!reason.empty()) j["reason"] = reason;
  return j;
}

Problem Problem::FromJson(const json& j) {
  Problem p;
  p.code = CodeForHttpStatus(j.value("status", 500));
  p.title = j.value("title", "");
  p.detail = j.value("detail", "");
  p.reason = j.value("reason", "");
  if (j.contains("errors")) {
    for (const auto& e : j["errors"])
      p.errors.push_back({e.value("path", ""), e.value("message", "")});
  }
  return p;
}

Problem MakeProblem(Code code, std::string detail, engine::FieldErrors errors) {
  Problem p;
  p.code = code;
  p.detail = std::move(detail);
  p.errors = std::move(errors);
  return p;
}

Problem ResultTooLarge(std::size_t bytes, std::size_t limit) {
  Problem p = MakeProblem(Code::kUnprocessable, "the result is " + std::to_string(bytes) +
                                                    " bytes, more than this server stores (" +
                                                    std::to_string(limit) +
                                                    "); ask for fewer points or outputs");
  p.title = "Job failed";
  p.reason = "result_too_large";
  return p;
}

}  // namespace cablessail::jobs
