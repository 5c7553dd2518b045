// Sweeps: submit, list, get, the table (JSON or CSV), its statistics, cancel, retry, extend.
#include "api/handlers/handlers.hpp"

#include <algorithm>
#include <cctype>

#include "api/conditional.hpp"
#include "api/http_problem.hpp"
#include "api/list_query.hpp"
#include "api/sweep_json.hpp"
#include "jobs/auth/auth.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/core/csv.hpp"
#include "jobs/sweep/sweep_statistics.hpp"

namespace cablessail::api::handlers {
namespace {

using jobs::Code;
using jobs::MakeProblem;
using jobs::Problem;

// The sweep with a weak ETag of its JSON (Retry-After while children are live); 304 for a GET
// whose If-None-Match matches.
void SendSweep(Call& call, int status, const jobs::SweepRecord& sweep) {
  const auto definition = jobs::SweepDefinition::FromJson(json::parse(sweep.definition));
  const std::string body = SweepToJson(sweep, call.service().SweepParallelism(definition)).dump();
  const std::string etag = "W/\"" + jobs::Sha256Hex(body).substr(0, 32) + "\"";
  call.res.set_header("ETag", etag);
  if (sweep.counts.queued + sweep.counts.running > 0) call.res.set_header("Retry-After", "1");
  if (status == 200 && IfNoneMatchHits(call.req, etag)) {
    call.res.status = 304;
    return;
  }
  call.res.status = status;
  call.res.set_content(body, kJson);
}

void NotFoundSweep(Call& call, const std::string& id) {
  SendProblem(call.res, MakeProblem(Code::kNotFound, "no sweep " + id));
}

void SendSweepTable(Call& call, bool csv) {
  const std::string& id = call.param(0);
  const auto table = call.service().SweepTable(id, call.who);
  if (!table) return NotFoundSweep(call, id);
  call.res.status = 200;
  if (csv || call.req.get_header_value("Accept").find("text/csv") != std::string::npos) {
    call.res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".csv\"");
    call.res.set_content(SweepCsv(table->definition, table->rows), jobs::kCsvMediaType);
  } else {
    call.res.set_content(jobs::SweepTableJson(table->definition, table->rows), kJson);
  }
}

// cancel, retry, extend: one shape (the service checks project and ownership).
void SendChange(Call& call, const std::variant<jobs::SweepRecord, Problem>& outcome) {
  if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(call.res, *problem);
  SendSweep(call, 202, std::get<jobs::SweepRecord>(outcome));
}

// kind, tag, limit and cursor (and state, checked here).
void ParseListFilter(const Call& call, jobs::ListFilter& filter, engine::FieldErrors& errors) {
  const auto& req = call.req;
  if (req.has_param("state")) {
    filter.state = jobs::ParseState(req.get_param_value("state"));
    if (!filter.state) errors.push_back({"/query/state", "must be one of " + jobs::StateNames()});
  }
  if (req.has_param("kind")) {
    filter.kind = req.get_param_value("kind");
    if (!call.service().kinds().Find(*filter.kind))
      errors.push_back({"/query/kind", "is not a known kind"});
  }
  if (req.has_param("tag")) filter.tags = {req.get_param_value("tag")};
  if (req.has_param("limit")) {
    const std::string text = req.get_param_value("limit");
    const bool digits =
        !text.empty() && text.size() <= 4 && std::all_of(text.begin(), text.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c));
        });
    const int limit = digits ? std::stoi(text) : 0;
    if (limit < 1 || limit > 1000) {
      errors.push_back({"/query/limit", "must be an integer from 1 to 1000"});
    } else {
      filter.limit = limit;
    }
  }
  if (req.has_param("cursor")) {
    filter.before_seq = DecodeSeqCursor(req.get_param_value("cursor"));
    if (!filter.before_seq)
      errors.push_back({"/query/cursor", "is not a cursor this server issued"});
  }
}

}  // namespace

void SubmitSweep(Call& call) {
  std::optional<std::string> key;
  if (!ReadIdempotencyKey(call, key)) return;
  auto outcome = call.service().SubmitSweep(call.body, key, call.who);
  if (auto* problem = std::get_if<Problem>(&outcome)) return SendProblem(call.res, *problem);
  const auto& submitted = std::get<jobs::SweepSubmitResult>(outcome);
  call.res.set_header("Location", "/v1/sweeps/" + submitted.sweep.id);
  SendSweep(call, submitted.created ? 202 : 200, submitted.sweep);
}

void ListSweeps(Call& call) {
  engine::FieldErrors errors;
  UnknownParams(call, {"state", "kind", "tag", "limit", "cursor"}, errors);
  jobs::ListFilter filter;
  ParseListFilter(call, filter, errors);
  if (!errors.empty()) return InvalidQuery(call, std::move(errors));
  // A sweep's state is derived from its children, so the state filter runs over pages here.
  const int limit = filter.limit;
  const auto wanted = filter.state;
  filter.state.reset();
  filter.limit = wanted ? 200 : limit + 1;
  std::vector<json> items;
  std::optional<std::int64_t> last_seq;
  bool more = false;
  for (;;) {
    auto rows = call.service().ListSweeps(filter, call.who);
    for (const auto& r : rows) {
      const auto d = jobs::SweepDefinition::FromJson(json::parse(r.definition));
      json item = SweepToJson(r, call.service().SweepParallelism(d));
      if (wanted && item["state"] != *wanted) continue;
      if (static_cast<int>(items.size()) == limit) {
        more = true;
        break;
      }
      items.push_back(std::move(item));
      last_seq = r.seq;
    }
    if (more || static_cast<int>(rows.size()) < filter.limit || rows.empty()) break;
    filter.before_seq = rows.back().seq;
  }
  json next = nullptr;
  if (more && last_seq) {
    // Appended, not "s" + to_string(): GCC 12 warns falsely (-Wrestrict) on that inlined insert.
    std::string cursor = "s";
    cursor += std::to_string(*last_seq);
    next = jobs::Base64Url(cursor);
    SetNextLink(call, next.get<std::string>());
  }
  SendJson(call.res, 200, {{"items", items}, {"next_cursor", next}});
}

void GetSweep(Call& call) {
  const auto sweep = call.service().GetSweep(call.param(0), call.who);
  if (!sweep) return NotFoundSweep(call, call.param(0));
  SendSweep(call, 200, *sweep);
}

void GetSweepTable(Call& call) { SendSweepTable(call, false); }
void GetSweepTableCsv(Call& call) { SendSweepTable(call, true); }

// ?column=C[&above=X|&below=X|&equals=V][&quantiles=..][&method=..][&sobol=..]
// (jobs/sweep/sweep_statistics.hpp); partial while children run.
void GetSweepStatistics(Call& call) {
  const std::string& id = call.param(0);
  const auto table = call.service().SweepTable(id, call.who);
  if (!table) return NotFoundSweep(call, id);
  std::map<std::string, std::string> params(call.req.params.begin(), call.req.params.end());
  const auto query = jobs::ParseStatisticsQuery(params, table->definition);
  if (auto* problem = std::get_if<Problem>(&query)) return SendProblem(call.res, *problem);
  const auto statistics =
      jobs::SweepStatistics(table->definition, table->rows, std::get<jobs::StatisticsQuery>(query));
  if (auto* problem = std::get_if<Problem>(&statistics)) return SendProblem(call.res, *problem);
  SendJson(call.res, 200, std::get<json>(statistics));
}

void CancelSweep(Call& call) {
  SendChange(call, call.service().CancelSweep(call.param(0), call.who));
}

void RetrySweep(Call& call) {
  SendChange(call, call.service().RetrySweep(call.param(0), call.who));
}

void ExtendSweep(Call& call) {
  SendChange(call, call.service().ExtendSweep(call.param(0), call.body, call.who));
}

}  // namespace cablessail::api::handlers
