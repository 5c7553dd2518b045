#include "jobs/core/problem.hpp"

namespace cablessail::jobs {
namespace {

struct CodeInfo {
  Code code;
  int status;
  const char* slug;
  const char* title;
};

// The single table of the core's problem types. Add a row when Code grows.
constexpr CodeInfo kCodes[] = {
    {Code::kBadRequest, 400, "bad-request", "Malformed request"},
    {Code::kForbidden, 403, "forbidden", "Not allowed for this role"},
    {Code::kNotFound, 404, "not-found", "Not found"},
    {Code::kConflict, 409, "conflict", "Conflict with the resource's state"},
    {Code::kUnprocessable, 422, "validation-error", "Request failed validation"},
    {Code::kTooManyRequests, 429, "too-many-requests", "Too many requests"},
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

int StoredStatus(Code code) { return Info(code).status; }
const char* Slug(Code code) { return Info(code).slug; }
const char* DefaultTitle(Code code) { return Info(code).title; }

json ProblemJson(const char* slug, const std::string& title, int status, const std::string& detail,
                 const engine::FieldErrors& errors, const std::string& reason) {
  json j = {{"type", std::string("urn:cablessail:problem:") + slug},
            {"title", title},
            {"status", status},
            {"detail", detail},
            {"errors", json::array()}};
  for (const auto& e : errors) j["errors"].push_back({{"path", e.path}, {"message", e.message}});
  if (!reason.empty()) j["reason"] = reason;
  return j;
}

json Problem::ToJson() const {
  const auto& info = Info(code);
  return ProblemJson(info.slug, title.empty() ? info.title : title, info.status, detail, errors,
                     reason);
}

Problem Problem::FromJson(const json& j) {
  Problem p;
  const int status = j.value("status", 500);
  for (const auto& info : kCodes) {
    if (info.status == status) p.code = info.code;
  }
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
