#include "jobs/store/slurm_store.hpp"

#include <map>
#include <nlohmann/json.hpp>

#include "jobs/core/problem.hpp"
#include "jobs/store/queue.hpp"
#include "jobs/store/store_rows.hpp"

namespace cablessail::jobs {
namespace {

using nlohmann::json;

constexpr double kNeverExpires = 9e15;  // seconds since 1970: Slurm tracks these rows, not leases

std::string ProblemText(const std::string& type, const std::string& detail,
                        const std::string& reason) {
  return json{{"type", "urn:cablessail:problem:" + type},
              {"title", "Job failed"},
              {"status", reason == "timeout" ? 422 : 500},
              {"detail", detail},
              {"errors", json::array()},
              {"reason", reason}}
      .dump();
}

}  // namespace

std::vector<SlurmClaim> ClaimForSlurm(Store& store, int limit) {
  std::vector<SlurmClaim> claims;
  store.WriteWith([&](Connection& db) {
    claims.clear();
    auto s = db.Prepare(
        "SELECT id, kind, spec, attempt, sweep_id FROM jobs WHERE executor = 'slurm' AND state "
        "= " +
        SqlState(JobState::kQueued) + " AND slurm_submission IS NULL ORDER BY seq LIMIT ?1");
    s.Bind(1, static_cast<std::int64_t>(limit));
    std::map<std::string, size_t> by_sweep;
    while (s.Step()) {
      const auto sweep = s.OptText(4);
      size_t at = claims.size();
      if (sweep && by_sweep.count(*sweep)) {
        at = by_sweep[*sweep];
      } else {
        claims.push_back({NewId('u'), sweep, {}});
        if (sweep) by_sweep[*sweep] = at;
      }
      claims[at].children.push_back(
          {s.Text(0), s.Text(1), s.Text(2), static_cast<int>(s.Int(3)) + 1});
    }
    for (const auto& c : claims) {
      for (const auto& child : c.children) {
        db.Prepare(
              "UPDATE jobs SET slurm_submission = ?1, attempt = attempt + 1, version = version + "
              "1 WHERE id = ?2")
            .Bind(1, c.submission)
            .Bind(2, child.id)
            .Run();
      }
    }
  });
  return claims;
}

void RecordSlurmIds(Store& store, const std::vector<std::pair<std::string, std::string>>& ids) {
  store.WriteWith([&](Connection& db) {
    for (const auto& [id, slurm_id] : ids) {
      db.Prepare("UPDATE jobs SET slurm_job_id = ?1, version = version + 1 WHERE id = ?2")
          .Bind(1, slurm_id)
          .Bind(2, id)
          .Run();
    }
  });
}

void ReleaseSubmission(Store& store, const std::string& submission) {
  store.WriteWith([&](Connection& db) {
    db.Prepare(
          "UPDATE jobs SET slurm_submission = NULL, slurm_job_id = NULL, attempt = attempt - 1, "
          "version = version + 1 WHERE slurm_submission = ?1 AND state = " +
          SqlState(JobState::kQueued))
        .Bind(1, submission)
        .Run();
  });
}

std::vector<SlurmLiveRow> LiveSlurmRows(Store& store) {
  return store.ReadWith([](Connection& db) {
    auto s = db.Prepare(
        "SELECT id, state, slurm_submission, slurm_job_id, sweep_id, attempt, cancel_requested "
        "FROM jobs WHERE executor = 'slurm' AND state IN " +
        SqlStates({JobState::kQueued, JobState::kRunning}) +
        " AND "
        "slurm_submission IS NOT NULL");
    std::vector<SlurmLiveRow> rows;
    while (s.Step()) {
      rows.push_back({s.Text(0), StoredState(s.Text(1)), s.Text(2), s.OptText(3), s.OptText(4),
                      static_cast<int>(s.Int(5)), s.Int(6) != 0});
    }
    return rows;
  });
}

void MarkSlurmRunning(Store& store, const std::vector<std::string>& slurm_job_ids) {
  if (slurm_job_ids.empty()) return;
  store.WriteWith([&](Connection& db) {
    const std::string now = Rfc3339Now();
    for (const auto& sid : slurm_job_ids) {
      db.Prepare("UPDATE jobs SET state = " + SqlState(JobState::kRunning) +
                 ", started_at = ?1, lease_owner = ?2, "
                 "lease_expires_at = ?3, version = version + 1 WHERE slurm_job_id = ?4 AND state "
                 "= " +
                 SqlState(JobState::kQueued) + " AND executor = 'slurm'")
          .Bind(1, now)
          .Bind(2, std::string(kSlurmOwner))
          .Bind(3, kNeverExpires)
          .Bind(4, sid)
          .Run();
    }
  });
}

namespace {

// Finishes the children whose results were read, in one transaction; `finished[i]` says which
// committed (a child no longer live under its Slurm id is never finished twice).
int FinishSlurmChildren(Store& store, const std::vector<SlurmIngest>& results,
                        const std::vector<Store::Finish>& finishes, std::vector<bool>& finished) {
  int done = 0;
  store.WriteWith([&](Connection& db) {
    done = 0;
    const std::string now = Rfc3339Now();
    for (size_t i = 0; i < results.size(); ++i) {
      const SlurmIngest& r = results[i];
      // A child whose task ended before a poll saw it running was never marked running.
      db.Prepare("UPDATE jobs SET state = " + SqlState(JobState::kRunning) +
                 ", started_at = COALESCE(started_at, ?1), "
                 "lease_owner = ?2, lease_expires_at = ?3 WHERE id = ?4 AND slurm_job_id = ?5 AND "
                 "state IN " +
                 SqlStates({JobState::kQueued, JobState::kRunning}) + " AND executor = 'slurm'")
          .Bind(1, now)
          .Bind(2, std::string(kSlurmOwner))
          .Bind(3, kNeverExpires)
          .Bind(4, r.id)
          .Bind(5, r.slurm_job_id)
          .Run();
      if (db.Changes() != 1) continue;
      finished[i] = FinishIn(db, finishes[i], kSlurmOwner);
      if (finished[i]) ++done;
    }
  });
  return done;
}

}  // namespace

int IngestSlurmResults(Store& store, const std::vector<SlurmIngest>& results) {
  if (results.empty()) return 0;
  std::vector<Store::Finish> finishes;
  finishes.reserve(results.size());
  std::vector<bool> finished(results.size(), false);
  int done = 0;
  try {
    for (const auto& r : results) {
      const bool succeeded = r.result.state == JobState::kSucceeded;  // as the result file says
      Store::Finish& f = finishes.emplace_back(
          Store::Finish{r.id, succeeded ? JobState::kSucceeded : JobState::kFailed, std::nullopt,
                        std::nullopt, r.collected, r.numbers, std::nullopt, std::nullopt});
      (succeeded ? f.result : f.error) = r.result.payload;
      store.StageResult(f);  // outside the writer: a large result goes to its artifact file
    }
    done = FinishSlurmChildren(store, results, finishes, finished);
  } catch (...) {
    // Nothing committed: no artifact written here may stay (the next poll reads the files again).
    for (const auto& f : finishes) store.DiscardStaged(f);
    throw;
  }
  for (size_t i = 0; i < finishes.size(); ++i) {
    if (!finished[i]) store.DiscardStaged(finishes[i]);
  }
  return done;
}

void EndSlurmChildren(Store& store, const std::vector<std::pair<std::string, std::string>>& ids,
                      SlurmEnd how, int max_attempts) {
  if (ids.empty()) return;
  store.WriteWith([&](Connection& db) {
    const std::string now = Rfc3339Now();
    const std::string lost = ProblemText("worker-lost",
                                         "its Slurm task ended without a result file " +
                                             std::to_string(max_attempts) + " time(s); giving up",
                                         "worker_lost");
    const std::string timeout =
        ProblemText("timeout", "its Slurm task reached its time limit (TIMEOUT)", "timeout");
    for (const auto& [id, slurm_id] : ids) {
      if (how == SlurmEnd::kLost) {
        db.Prepare(
              "UPDATE jobs SET state = CASE WHEN attempt >= ?1 THEN " +
              SqlState(JobState::kFailed) + " ELSE " + SqlState(JobState::kQueued) +
              " END, "
              "error = CASE WHEN attempt >= ?1 THEN ?2 END, finished_at = CASE WHEN attempt >= "
              "?1 THEN ?3 END, started_at = CASE WHEN attempt >= ?1 THEN started_at END, "
              "slurm_submission = CASE WHEN attempt >= ?1 THEN slurm_submission END, "
              "slurm_job_id = CASE WHEN attempt >= ?1 THEN slurm_job_id END, lease_owner = NULL, "
              "progress = 0, version = version + 1 WHERE id = ?4 AND slurm_job_id = ?5 AND state "
              "IN " +
              SqlStates({JobState::kQueued, JobState::kRunning}))
            .Bind(1, max_attempts)
            .Bind(2, lost)
            .Bind(3, now)
            .Bind(4, id)
            .Bind(5, slurm_id)
            .Run();
      } else {
        db.Prepare(
              "UPDATE jobs SET state = ?1, error = ?2, finished_at = ?3, lease_owner = NULL, "
              "version = version + 1 WHERE id = ?4 AND slurm_job_id = ?5 AND state IN " +
              SqlStates({JobState::kQueued, JobState::kRunning}))
            .Bind(1, std::string(StateName(how == SlurmEnd::kTimeout ? JobState::kFailed
                                                                     : JobState::kCancelled)))
            .Bind(2, how == SlurmEnd::kTimeout ? std::optional<std::string>(timeout) : std::nullopt)
            .Bind(3, now)
            .Bind(4, id)
            .Bind(5, slurm_id)
            .Run();
      }
    }
  });
}

std::vector<std::string> TasksToCancel(Store& store, const std::string& submission) {
  return store.ReadWith([&](Connection& db) {
    auto s = db.Prepare(
        "SELECT slurm_job_id FROM jobs WHERE slurm_submission = ?1 AND slurm_job_id IS NOT NULL "
        "AND executor = 'slurm' GROUP BY slurm_job_id HAVING SUM(state = " +
        SqlState(JobState::kCancelled) +
        " OR "
        "cancel_requested) > 0 AND SUM(state IN " +
        SqlStates({JobState::kQueued, JobState::kRunning}) +
        " AND NOT "
        "cancel_requested) = 0");
    s.Bind(1, submission);
    std::vector<std::string> out;
    while (s.Step()) out.push_back(s.Text(0));
    return out;
  });
}

}  // namespace cablessail::jobs
