// GET /v1/jobs/{id}/result: the stored result (inline or streamed from its artifact file) with a
// strong ETag and Range support, or with ?table= the part of it at a JSON pointer (CSV on request).
#include "api/conditional.hpp"
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"
#include "api/result_stream.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/core/csv.hpp"

namespace cablessail::api::handlers {
namespace {

using jobs::Code;
using jobs::MakeProblem;
using jobs::Problem;

// RFC 9110 §14.1.2: each range is first-last (last open, or past the end: then the last byte)
// or a suffix -n (httplib: first -1, second n). The satisfiable ones, clamped to the body (416
// only when none is, §15.5.17).
httplib::Ranges SatisfiableRanges(const httplib::Ranges& ranges, std::int64_t size) {
  httplib::Ranges kept;
  for (auto r : ranges) {
    if (r.first < 0) {
      if (r.second > 0 && size > 0) kept.push_back(r);
      continue;
    }
    if (r.first >= size || (r.second >= 0 && r.second < r.first)) continue;
    if (r.second >= size) r.second = size - 1;
    kept.push_back(r);
  }
  return kept;
}

// A stored result never changes, so its ETag is strong (the SHA-256 of its bytes, stored with
// an artifact) and the client may keep it for good (private: a result belongs to a project).
// An artifact is streamed from its file.
void SendResult(Call& call, const jobs::StoredResult& stored) {
  auto& res = call.res;
  const auto& artifact = stored.artifact;
  const std::string etag = QuotedETag(artifact ? artifact->sha256 : jobs::Sha256Hex(stored.text));
  // (on a result sent or not modified only, never on a problem)
  const auto cacheable = [&] {
    res.set_header("ETag", etag);
    res.set_header("Cache-Control", "private, max-age=31536000, immutable");
  };
  if (IfNoneMatchHits(call.req, etag)) {
    cacheable();
    res.status = 304;
    return;
  }
  const std::int64_t size =
      artifact ? artifact->bytes : static_cast<std::int64_t>(stored.text.size());
  // httplib's own ranges, which it applies as it writes (see BeforeWrite in http_api.cpp)
  auto& ranges = const_cast<httplib::Request&>(call.req).ranges;
  const auto kept = SatisfiableRanges(ranges, size);
  if (!ranges.empty() && kept.empty()) {
    res.set_header("Content-Range", "bytes */" + std::to_string(size));
    return SendProblem(
        res,
        MakeHttpProblem(HttpCode::kRangeNotSatisfiable,
                        "the result has " + std::to_string(size) +
                            " bytes; the Range asks for bytes outside them",
                        {{"/headers/Range", "lies outside bytes 0-" + std::to_string(size - 1)}}));
  }
  // httplib 0.11 labels each part of a multipart answer from a streamed body "/0" for its
  // size, so an artifact answers one range at most (a server may ignore Range: RFC 9110 §14.2).
  ranges = artifact && kept.size() > 1 ? httplib::Ranges{} : kept;
  if (!artifact) {
    res.status = 200;
    res.set_content(stored.text, kJson);
  } else if (!StreamArtifact(call.service().artifacts(), *artifact, res)) {
    SendProblem(res, MakeProblem(Code::kInternal, "the result file " + artifact->file +
                                                      " is missing or damaged on the server"));
    return;
  }
  cacheable();
  // A Range request (a client resuming a large download): httplib cuts the body to the ranges
  // when the handler answers 206.
  if (!call.req.ranges.empty()) res.status = 206;
}

// ?table=<pointer>: that part of the result, as CSV when asked for.
void SendTable(Call& call, const std::string& text) {
  for (const auto& [name, value] : call.req.params) {
    if (name != "table") {
      return InvalidQuery(call, {{"/query/" + name, "is not a known parameter"}});
    }
  }
  const std::string pointer = call.req.get_param_value("table");
  const json result = json::parse(text);
  json table;
  try {
    table = result.at(json::json_pointer(pointer));
  } catch (const json::exception&) {
    return SendProblem(call.res,
                       MakeProblem(Code::kUnprocessable, "no table at " + pointer,
                                   {{"/query/table", "is not a JSON pointer into the result"}}));
  }
  // JSON or CSV by Accept, so caches key on it; each body's ETag is its SHA-256 (a result never
  // changes, so neither does a part of it).
  call.res.set_header("Vary", "Accept");
  std::string body;
  const char* type = kJson;
  if (call.req.get_header_value("Accept").find("text/csv") == std::string::npos) {
    body = table.dump();
  } else {
    auto csv = jobs::TableToCsv(table);
    if (auto* error = std::get_if<jobs::CsvError>(&csv)) {
      return SendProblem(call.res, MakeProblem(Code::kUnprocessable, pointer + " " + error->message,
                                               {{"/query/table", error->message}}));
    }
    body = std::move(std::get<std::string>(csv));
    type = jobs::kCsvMediaType;
    call.res.set_header("Content-Disposition", "attachment; filename=\"table.csv\"");
  }
  const std::string etag = QuotedETag(jobs::Sha256Hex(body));
  call.res.set_header("ETag", etag);
  call.res.set_header("Cache-Control", "private, max-age=31536000, immutable");
  if (IfNoneMatchHits(call.req, etag)) {
    call.res.status = 304;
    return;
  }
  call.res.status = 200;
  call.res.set_content(body, type);
}

}  // namespace

void GetJobResult(Call& call) {
  const auto job = call.service().Get(call.param(0), call.who);
  if (!job) return NotFoundJob(call, call.param(0));
  if (job->state != jobs::JobState::kSucceeded) {
    const std::string state(jobs::StateName(job->state));
    const bool live = jobs::IsLive(job->state);
    Problem p = MakeProblem(Code::kConflict,
                            "job " + job->id + " is " + state +
                                (live ? "; poll it until it has finished" : "; it has no result"));
    p.errors.push_back({"/state", "is " + state + ", not " +
                                      std::string(jobs::StateName(jobs::JobState::kSucceeded))});
    if (live) call.res.set_header("Retry-After", "1");
    return SendProblem(call.res, p);
  }
  auto stored = call.service().ResultLocation(job->id, call.who);
  if (!stored) return SendProblem(call.res, MakeProblem(Code::kInternal, "result missing"));
  if (!call.req.params.empty())
    return SendTable(call, call.service().ResultText(std::move(*stored)));
  SendResult(call, *stored);
}

}  // namespace cablessail::api::handlers
