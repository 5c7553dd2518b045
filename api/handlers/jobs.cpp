// Jobs: submit, list, get, cancel, edit, and the request that reproduces one.
#include "api/conditional.hpp"
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"
#include "api/job_json.hpp"
#include "api/list_query.hpp"
#include "api/request_checks.hpp"
#include "jobs/core/request.hpp"
#include "jobs/core/schema.hpp"
#include "jobs/results/compare.hpp"

namespace cablessail::api::handlers {
namespace {

using jobs::Code;
using jobs::MakeProblem;
using jobs::Problem;

std::string State(const jobs::JobRecord& job) { return std::string(jobs::StateName(job.state)); }

// One field of a PATCH body into `patch`, or its error.
void ParsePatchField(const std::string& key, const json& v, const jobs::KindRegistry& kinds,
                     jobs::JobPatch& patch, engine::FieldErrors& errors) {
  const std::string path = jobs::JsonPointerAppend("", key);
  if (key == "name" || key == "note") {
    const size_t max = key == "name" ? 200 : 4000;
    auto& field = key == "name" ? patch.name : patch.note;
    if (v.is_null()) {
      field = std::optional<std::string>();
    } else if (!v.is_string() || v.get<std::string>().empty() ||
               v.get<std::string>().size() > max) {
      errors.push_back(
          {path, "must be null or a string of 1 to " + std::to_string(max) + " characters"});
    } else {
      field = std::optional<std::string>(v.get<std::string>());
    }
  } else if (key == "tags") {
    // The submission envelope's tag rules, so a tag patched in is one a POST would accept.
    auto parsed = jobs::ParseJobRequest({{"tags", v}}, kinds);
    const auto* problem = std::get_if<Problem>(&parsed);
    for (const auto& e : problem ? problem->errors : engine::FieldErrors{}) {
      if (e.path.rfind("/tags", 0) == 0) errors.push_back(e);
    }
    if (v.is_array()) {
      patch.tags.emplace();
      for (const auto& t : v) {
        if (t.is_string()) patch.tags->push_back(t.get<std::string>());
      }
    }
  } else if (key == "spec" || key == "result" || key == "kind") {
    errors.push_back({path, "is immutable; submit a new job instead"});
  } else {
    errors.push_back({path, "is not a field that can be edited (name, tags, note)"});
  }
}

// If-Match (RFC 9110 §13.1.1): "*" (any current version: nullopt) or a list of the job's ETags,
// compared strongly: the version one of them names if it is the current one, else -1 (412).
// Anything else is a 400 rather than a condition silently dropped. (httplib 0.11 drops a header
// with an empty value before any handler sees it, so an empty If-Match reads as none.)
bool ReadIfMatch(Call& call, const std::string& id, std::optional<std::int64_t>& version) {
  if (!call.req.has_header("If-Match")) return true;
  const auto tags = ParseETagList(call.req.get_header_value("If-Match"));
  if (!tags) {
    SendProblem(
        call.res,
        MakeProblem(Code::kBadRequest,
                    "If-Match must be * or a list of ETags as GET /v1/jobs/" + id + " gives them",
                    {{"/headers/If-Match", "must be * or a list of quoted ETags"}}));
    return false;
  }
  if (tags->front() == "*") return true;
  version = -1;
  if (tags->size() == 1) {
    version = VersionInJobETag(id, tags->front());
    return true;
  }
  const auto job = call.service().Get(id, call.who);
  for (const auto& tag : *tags) {
    if (job && VersionInJobETag(id, tag) == job->version) version = job->version;
  }
  return true;
}

}  // namespace

void SubmitJob(Call& call) {
  std::optional<std::string> key;
  if (!ReadIdempotencyKey(call, key)) return;
  auto outcome = call.service().Submit(call.body, key, call.who);
  if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(call.res, *problem);
  const auto& submitted = std::get<jobs::SubmitResult>(outcome);
  call.res.set_header("Location", "/v1/jobs/" + submitted.job.id);
  SendJob(call, submitted.created ? 202 : 200, submitted.job);
}

void ListJobs(Call& call) {
  jobs::ListFilter filter;
  bool summary = false;
  auto errors = ParseListQuery(RawQuery(call.req), call.service().kinds(), filter, summary);
  if (!errors.empty()) return InvalidQuery(call, std::move(errors));
  const int limit = filter.limit;
  filter.limit = limit + 1;  // one extra row tells whether there is a next page
  auto rows = call.service().List(filter, call.who);
  filter.limit = limit;
  std::string body = "{\"items\":[";
  for (int i = 0; i < static_cast<int>(rows.size()) && i < limit; ++i) {
    if (i > 0) body += ',';
    body += JobJsonText(rows[i], summary);
  }
  json next = nullptr;
  if (static_cast<int>(rows.size()) > limit) {
    next = NextCursor(filter, rows[limit - 1], limit);
    SetNextLink(call, next.get<std::string>());
  }
  body += "],\"next_cursor\":" + next.dump() + "}";
  call.res.status = 200;
  call.res.set_content(body, kJson);
}

void GetJob(Call& call) {
  const auto job = call.service().Get(call.param(0), call.who);
  if (!job) return NotFoundJob(call, call.param(0));
  const std::string etag = JobETag(*job);
  if (IfNoneMatchHits(call.req, etag)) {
    call.res.status = 304;
    call.res.set_header("ETag", etag);
    if (jobs::IsLive(job->state)) call.res.set_header("Retry-After", "1");
    return;
  }
  SendJob(call, 200, *job);
}

void CancelJob(Call& call) {
  const std::string& id = call.param(0);
  const auto outcome = call.service().Cancel(id, call.who);
  if (outcome == jobs::CancelOutcome::kNotFound) return NotFoundJob(call, id);
  if (outcome == jobs::CancelOutcome::kForbidden) return NotOwner(call, id);
  const auto job = call.service().Get(id, call.who);
  if (outcome == jobs::CancelOutcome::kFinished) {
    Problem p = MakeProblem(Code::kConflict,
                            "job " + job->id + " has already finished (" + State(*job) + ")");
    p.errors.push_back({"/state", "is " + State(*job)});
    return SendProblem(call.res, p);
  }
  SendJob(call, outcome == jobs::CancelOutcome::kCancelled ? 200 : 202, *job);
}

void PatchJob(Call& call) {
  const std::string& id = call.param(0);
  const json& body = call.body;
  engine::FieldErrors errors;
  jobs::JobPatch patch;
  if (!body.is_object()) errors.push_back({"", "must be an object"});
  for (auto it = body.begin(); body.is_object() && it != body.end(); ++it) {
    ParsePatchField(it.key(), it.value(), call.service().kinds(), patch, errors);
  }
  if (!errors.empty()) {
    return SendProblem(call.res, MakeProblem(Code::kUnprocessable,
                                             std::to_string(errors.size()) +
                                                 " field(s) failed validation; see errors",
                                             errors));
  }
  std::optional<std::int64_t> if_version;
  if (!ReadIfMatch(call, id, if_version)) return;
  const auto out = call.service().Update(id, patch, if_version, call.who);
  using S = jobs::PatchOutcome::Status;
  if (out.status == S::kNotFound) return NotFoundJob(call, id);
  if (out.status == S::kForbidden) return NotOwner(call, id);
  if (out.status == S::kPreconditionFailed) {
    call.res.set_header("ETag", JobETag(id, out.job->version));
    return SendProblem(call.res,
                       MakeHttpProblem(HttpCode::kPreconditionFailed,
                                       "job " + id +
                                           " changed since the ETag in If-Match; "
                                           "GET it again and reapply the edit",
                                       {{"/headers/If-Match", "does not match the current ETag"}}));
  }
  SendJob(call, 200, *out.job);
}

void GetJobRequest(Call& call) {
  const auto job = call.service().Get(call.param(0), call.who);
  if (!job) return NotFoundJob(call, call.param(0));
  SendJson(call.res, 200, jobs::JobRequestJson(*job));
}

}  // namespace cablessail::api::handlers
