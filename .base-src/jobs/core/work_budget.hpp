// Bounds on the total work and output of one job, checked on the normalised spec at submission,
// so a job that would run for hours or produce a result too big to store is a 422 naming the
// limit, not a worker busy for an hour and a row SQLite refuses. Each schema bounds its fields
// one by one; these bound their products.
#pragma once

#include <string>

#include "engine/common/status.hpp"
#include "jobs/core/problem.hpp"

namespace cablessail::jobs {

// Errors (paths relative to the spec) for a kind's normalised spec that exceeds its budget.
engine::FieldErrors CheckWorkBudget(const std::string& kind, const json& spec);

}  // namespace cablessail::jobs
