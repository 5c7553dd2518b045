// Where a job runs. The store is the one source of truth for every job's state; an executor
// only moves specs out and results in. Two executors exist:
//   local  the service's own worker pool (JobService: claim with a lease, heartbeat, finish) —
//          the default, and the only one that claims rows whose `executor` column is 'local';
//   slurm  jobs/slurm/slurm_executor.hpp: rows marked 'slurm' go out as Slurm batch jobs and
//   arrays.
// Each job row names its executor when it is inserted, so no two executors ever claim one job.
#pragma once

#include <set>
#include <string>
#include <variant>

#include "jobs/core/kind.hpp"
#include "jobs/core/problem.hpp"

namespace cablessail::jobs {

class Executor {
 public:
  virtual ~Executor() = default;
  virtual std::string name() const = 0;
  // Re-attaches to the work it had handed out before a restart, then starts tracking.
  virtual void Start() = 0;
  // Stops tracking; work already handed out keeps running outside and is re-attached on Start.
  virtual void Stop() = 0;
  // New work or a cancel request: look now rather than at the next poll.
  virtual void Wake() = 0;
};

// Which executor a request goes to when it does not say: the rule of the issue, e.g. sweeps of
// at least `min_sweep_points` points and every job of `kinds` go to Slurm when it is configured.
struct ExecutorRouting {
  bool slurm_configured = false;
  int min_sweep_points = 100;
  std::set<std::string> kinds = {"nn_fk"};
};

// "local" or "slurm" for a request body (its optional "executor" field), or a 422 naming
// /executor when it asks for what is not configured. points: a sweep's point count, else 0.
std::variant<std::string, Problem> ChooseExecutor(const json& body, const std::string& kind,
                                                  int points, const ExecutorRouting& routing);

}  // namespace cablessail::jobs

namespace cablessail::jobs {

// The request without its "executor" field (the service's, not the kind's): `body` itself when
// it has none, else a copy in `scratch`.
const json& WithoutExecutor(const json& body, json& scratch);

}  // namespace cablessail::jobs
