// A team's views across jobs: compare, the audit log, whoami.
#include "api/handlers/handlers.hpp"

#include <algorithm>
#include <cctype>

#include "api/http_problem.hpp"
#include "jobs/core/schema.hpp"
#include "jobs/results/compare.hpp"

namespace cablessail::api::handlers {

void CompareJobs(Call& call) {
  const auto& req = call.req;
  std::vector<std::string> ids;
  const std::string list = req.get_param_value("ids");
  for (size_t start = 0; start <= list.size();) {
    const size_t comma = std::min(list.find(',', start), list.size());
    ids.push_back(list.substr(start, comma - start));
    start = comma + 1;
  }
  const bool valid_ids = std::all_of(ids.begin(), ids.end(), [](const std::string& id) {
    return !id.empty() && id.size() <= 64 && jobs::IsValidName(id);
  });
  if (req.get_param_value_count("ids") != 1 || ids.size() < 2 || ids.size() > 10 || !valid_ids ||
      req.params.size() != 1) {
    return InvalidQuery(call, {{"/query/ids", "must be 2 to 10 job ids separated by commas"}});
  }
  std::vector<jobs::JobRecord> jobs_found;
  std::vector<std::optional<json>> results;
  for (const auto& id : ids) {
    auto job = call.service().Get(id, call.who);
    if (!job) return NotFoundJob(call, id);
    const auto result = job->state == jobs::JobState::kSucceeded
                            ? call.service().Result(id, call.who)
                            : std::nullopt;
    results.push_back(result ? std::optional<json>(json::parse(*result)) : std::nullopt);
    jobs_found.push_back(std::move(*job));
  }
  SendJson(call.res, 200, jobs::CompareJobs(jobs_found, results));
}

void ListAudit(Call& call) {
  const auto& req = call.req;
  int limit = 100;
  std::optional<std::int64_t> before;
  try {
    if (req.has_param("limit")) limit = std::stoi(req.get_param_value("limit"));
    if (req.has_param("before")) before = std::stoll(req.get_param_value("before"));
  } catch (const std::exception&) {
    limit = 0;
  }
  if (limit < 1 || limit > 1000) {
    return InvalidQuery(call, {{"/query/limit", "must be an integer from 1 to 1000"}});
  }
  json items = json::array();
  for (const auto& e : call.service().store().ListAudit(call.who.scope(), limit, before)) {
    items.push_back({{"seq", e.seq},
                     {"at", e.at},
                     {"actor", e.actor},
                     {"project", e.project},
                     {"action", e.action},
                     {"target", e.target},
                     {"detail", e.detail}});
  }
  SendJson(call.res, 200, {{"items", items}});
}

void WhoAmI(Call& call) {
  const auto& who = call.who;
  SendJson(call.res, 200,
           {{"user", who.user},
            {"project", who.project ? json(*who.project) : json(nullptr)},
            {"role", jobs::RoleName(who.role)},
            {"token_id", who.token_id.empty() ? json(nullptr) : json(who.token_id)}});
}

}  // namespace cablessail::api::handlers
