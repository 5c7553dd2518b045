#include "api/handlers/handlers.hpp"

#include <algorithm>

#include "api/http_problem.hpp"
#include "api/job_json.hpp"
#include "api/request_checks.hpp"

namespace cablessail::api::handlers {

void SendJob(Call& call, int status, const jobs::JobRecord& job) {
  call.res.set_header("ETag", JobETag(job));
  if (jobs::IsLive(job.state)) call.res.set_header("Retry-After", "1");
  call.res.status = status;
  call.res.set_content(JobJsonText(job), kJson);
}

void NotFoundJob(Call& call, const std::string& id) {
  SendProblem(call.res, jobs::MakeProblem(jobs::Code::kNotFound, "no job " + id));
}

void NotOwner(Call& call, const std::string& id) {
  SendProblem(call.res, jobs::MakeProblem(jobs::Code::kForbidden,
                                          "job " + id + " was created by another user; " +
                                              jobs::RoleName(call.who.role) +
                                              "s change only their own jobs"));
}

bool ReadIdempotencyKey(Call& call, std::optional<std::string>& key) {
  if (!call.req.has_header("Idempotency-Key")) return true;
  key = call.req.get_header_value("Idempotency-Key");
  if (IsIdempotencyKey(*key)) return true;
  constexpr const char* kRule =
      "must be 1 to 200 characters of letters, digits and . _ : ~ + / = -";
  SendProblem(call.res,
              jobs::MakeProblem(jobs::Code::kUnprocessable, std::string("Idempotency-Key ") + kRule,
                                {{"/headers/Idempotency-Key", kRule}}));
  return false;
}

void SetNextLink(Call& call, const std::string& cursor) {
  // The request's own query (as sent, still percent-encoded) with its cursor replaced; a
  // base64url cursor needs no escaping.
  const std::string& target = call.req.target;
  const size_t q = target.find('?');
  // Appended, not "<" + ...: GCC 12 warns falsely (-Wrestrict) on that inlined insert.
  std::string link = "<";
  link.append(target, 0, q);
  link += '?';
  for (size_t start = q == std::string::npos ? target.size() : q + 1; start < target.size();) {
    const size_t amp = std::min(target.find('&', start), target.size());
    const std::string item = target.substr(start, amp - start);
    start = amp + 1;
    if (item.empty() || item == "cursor" || item.rfind("cursor=", 0) == 0) continue;
    link += item + "&";
  }
  call.res.set_header("Link", link + "cursor=" + cursor + ">; rel=\"next\"");
}

void InvalidQuery(Call& call, engine::FieldErrors errors) {
  SendProblem(call.res, jobs::MakeProblem(jobs::Code::kUnprocessable, "invalid query parameters",
                                          std::move(errors)));
}

void UnknownParams(const Call& call, const std::set<std::string>& known,
                   engine::FieldErrors& errors) {
  for (const auto& [name, value] : call.req.params) {
    if (!known.count(name)) errors.push_back({"/query/" + name, "is not a known parameter"});
  }
}

}  // namespace cablessail::api::handlers
