// Bounds on the total work and output of one job, checked on the normalised spec at submission,
// so a job that would run for hours or produce a result too big to store is a 422 naming the
// limit, not a worker busy for an hour and a row SQLite refuses. Each schema bounds its fields
// one by one; these bound their products. A sweep's work is the sum of its points' JobWork, in
// per-job budgets (`--max-sweep-work`, checked by the queue).
#pragma once

#include <string>

#include "engine/common/status.hpp"
#include "jobs/core/problem.hpp"

namespace cablessail::jobs {

// The one place for `--max-search-evaluations`' default: the kind runs (max_evaluations x
// evaluations) one design_search may ask for.
inline constexpr int kDefaultMaxSearchEvaluations = 2000;
// What the server's options may raise it to (the design_search schema's maximum).
inline constexpr int kMaxSearchEvaluationsCeiling = 100000;

// Limits the server's configuration sets (the rest are constants sized from bench/).
struct WorkLimits {
  int max_search_evaluations = kDefaultMaxSearchEvaluations;
};

// Errors (paths relative to the spec) for a kind's normalised spec that exceeds its budget.
engine::FieldErrors CheckWorkBudget(const std::string& kind, const json& spec,
                                    const WorkLimits& limits = {});

// The spec's work as a fraction of its kind's per-job budget (the largest of the kind's bounded
// products over its limit, at the default limits); 0 for a kind without one.
double JobWork(const std::string& kind, const json& spec);

}  // namespace cablessail::jobs
