// A sweep's state, fraction done and ETA, from its children's counts.
#include <algorithm>
#include <cstdint>
#include <string>

#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {
std::string SweepState(const SweepProgress& p, bool cancel_requested) {
  const std::int64_t live = p.queued + p.running;
  const std::int64_t done = p.succeeded + p.failed + p.cancelled;
  JobState state = JobState::kRunning;
  if (live == 0) {
    state = cancel_requested && p.cancelled > 0 ? JobState::kCancelled
            : p.failed + p.cancelled > 0        ? JobState::kFailed
                                                : JobState::kSucceeded;
  } else if (p.running == 0 && done == 0) {
    state = JobState::kQueued;
  }
  return std::string(StateName(state));
}

double SweepFraction(const SweepProgress& p) {
  const double total =
      static_cast<double>(p.queued + p.running + p.succeeded + p.failed + p.cancelled);
  if (total == 0) return 1.0;
  return (static_cast<double>(p.succeeded + p.failed + p.cancelled) + p.running_progress) / total;
}

std::optional<double> SweepEtaSeconds(const SweepProgress& p, int parallel) {
  const double remaining = static_cast<double>(p.queued + p.running) - p.running_progress;
  if (remaining <= 0) return 0.0;
  if (p.mean_child_s <= 0) return std::nullopt;
  const double lanes = std::max(1.0, std::min<double>(parallel, p.queued + p.running));
  return remaining * p.mean_child_s / lanes;
}

}  // namespace cablessail::jobs
