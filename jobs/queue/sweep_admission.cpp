// What bounds a sweep's total work at submission (issue 27 item 4): the sum of its points' shares
// of the per-job work budget (--max-sweep-work, a 422: the sweep must be split) and the children
// its project may have waiting (--max-queued-children, a 429 with Retry-After: it clears as they
// run). The per-token submission rate of sweeps is the edge's (api/middleware.cpp).
#include <sstream>

#include "jobs/queue/service.hpp"

namespace cablessail::jobs {
namespace {

// How long a caller refused for the queued-children cap is asked to wait: a hint, not a promise
// (how fast children drain depends on their kind and the workers).
constexpr int kQueuedRetryAfterS = 60;

}  // namespace

std::vector<double> JobService::ChildWork(const PreparedSweep& prepared) {
  std::vector<double> work;
  work.reserve(prepared.children.size());
  for (const auto& c : prepared.children) work.push_back(c.work);
  return work;
}

std::optional<Problem> JobService::AdmitSweepChildren(const std::vector<double>& work,
                                                      const std::vector<NewSweepChild>& children,
                                                      const std::string& project) {
  double total = 0;
  long long queued = 0;
  for (size_t i = 0; i < children.size(); ++i) {
    if (children[i].reused_from) continue;
    total += i < work.size() ? work[i] : 0.0;
    ++queued;
  }
  if (total > options_.max_sweep_work) {
    std::ostringstream m;
    m << "the sweep's points add up to " << total
      << " per-job work budgets; must be <= " << options_.max_sweep_work
      << " (--max-sweep-work): split it into smaller sweeps";
    Problem p = MakeProblem(Code::kUnprocessable, m.str(), {{"/axes", m.str()}});
    p.reason = "invalid_spec";
    return p;
  }
  if (queued == 0) return std::nullopt;
  const long long waiting = store_.QueuedSweepChildren(project);
  if (waiting + queued > options_.max_queued_children) {
    std::ostringstream m;
    m << "project " << project << " has " << waiting << " sweep children queued; this sweep's "
      << queued << " more would pass the limit of " << options_.max_queued_children
      << " (--max-queued-children): retry when some have run";
    Problem p = MakeProblem(Code::kTooManyRequests, m.str());
    p.retry_after_s = kQueuedRetryAfterS;
    return p;
  }
  return std::nullopt;
}

}  // namespace cablessail::jobs
