#include <atomic>
#include <mutex>

#include "jobs/core/thread_team.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {

std::vector<SweepRow> RunSweepLocally(const PreparedSweep& prepared, const KindRegistry& kinds,
                                      int threads, const std::function<void(int, int)>& progress) {
  const JobKind* kind = kinds.Find(prepared.definition.kind);
  const int n = static_cast<int>(prepared.children.size());
  std::vector<SweepRow> rows(n);
  if (kind == nullptr) return rows;
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  engine::mission::MissionMemo memo;
  ThreadTeam team(threads);
  team.For(n, [&](int i) {
    const SweepChild& child = prepared.children[i];
    SweepRow& row = rows[i];
    row.index = child.index;
    row.point = child.values.dump();
    RunContext context;
    context.mission_memo = &memo;
    const RunOutcome outcome = kind->Run(json::parse(child.spec), context);
    if (outcome.result) {
      row.state = JobState::kSucceeded;
      row.collected = CollectValues(*outcome.result, prepared.definition.collect).dump();
    } else {
      row.state = JobState::kFailed;
      row.reason = outcome.error.reason.empty() ? "error" : outcome.error.reason;
    }
    const int finished = ++done;
    if (progress) {
      std::lock_guard lock(progress_mutex);
      progress(finished, n);
    }
  });
  return rows;
}

}  // namespace cablessail::jobs
