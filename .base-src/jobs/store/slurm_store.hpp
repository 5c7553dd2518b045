// The Slurm executor's rows in the job store (jobs/store/slurm_store.cpp). Every write is
// conditional on the row still being live and on the Slurm id it was handed out under, so a late
// result, a restarted service or a requeued task can never finish a job twice.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// A child as a Slurm array task runs it, and its outcome (see jobs/slurm/slurm_files.hpp).
struct ChunkChild {
  std::string id, kind, spec;  // spec: canonical JSON text, as stored
  int attempt = 1;
};

struct ChildResult {
  JobState state = JobState::kFailed;  // succeeded | failed
  std::string payload;                 // result JSON text (succeeded) or problem JSON text (failed)
};

// The lease owner of Slurm-run rows. Their lease never expires (Slurm, not a heartbeat, says
// whether they are alive), so the local reaper leaves them alone across restarts.
inline constexpr const char* kSlurmOwner = "slurm";

struct SlurmLiveRow {
  std::string id;
  JobState state = JobState::kQueued;  // queued | running
  std::string submission;
  std::optional<std::string> slurm_job_id, sweep_id;
  int attempt = 0;
  bool cancel_requested = false;
};

// Children claimed for one submission (one sweep's, or one plain job).
struct SlurmClaim {
  std::string submission;
  std::optional<std::string> sweep_id;
  std::vector<ChunkChild> children;
};

// Queued, not yet submitted Slurm rows (oldest first, at most `limit`), marked as handed to a
// new submission each (attempt + 1), grouped by sweep.
std::vector<SlurmClaim> ClaimForSlurm(Store& store, int limit);
// Records the Slurm id each child went out under.
void RecordSlurmIds(Store& store, const std::vector<std::pair<std::string, std::string>>& ids);
// Back to unsubmitted (sbatch failed, or a submission Slurm never saw): attempt - 1.
void ReleaseSubmission(Store& store, const std::string& submission);
std::vector<SlurmLiveRow> LiveSlurmRows(Store& store);
// Queued rows whose task Slurm runs now → running (started_at now).
void MarkSlurmRunning(Store& store, const std::vector<std::string>& slurm_job_ids);

struct SlurmIngest {
  std::string id, slurm_job_id;
  ChildResult result;
  std::optional<std::string> collected;
  std::optional<Store::ResultNumbers> numbers;  // of the result, from the document parsed here
};
// Finishes each child from its result file (if still live under that Slurm id); returns how many.
int IngestSlurmResults(Store& store, const std::vector<SlurmIngest>& results);

enum class SlurmEnd { kLost, kTimeout, kCancelled };
// Ends children without a result: lost → queued again to be resubmitted (or failed worker_lost
// after max_attempts); timeout → failed timeout; cancelled → cancelled.
void EndSlurmChildren(Store& store, const std::vector<std::pair<std::string, std::string>>& ids,
                      SlurmEnd how, int max_attempts);
// Slurm ids of a submission's tasks with a cancelled child and no child still wanted.
std::vector<std::string> TasksToCancel(Store& store, const std::string& submission);

}  // namespace cablessail::jobs
