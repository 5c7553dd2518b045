// A sweep's children counted by state, as the store reads them and the sweep logic uses them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace cablessail::jobs {

struct SweepProgress {
  std::int64_t queued = 0, running = 0, succeeded = 0, failed = 0, cancelled = 0;
  std::int64_t reused = 0;        // succeeded children linked to an earlier identical job
  double running_progress = 0.0;  // sum of the running children's progress
  double mean_child_s = 0.0;      // mean wall time of the children that ran and finished
  std::optional<std::string> last_finished_at;
};

}  // namespace cablessail::jobs
