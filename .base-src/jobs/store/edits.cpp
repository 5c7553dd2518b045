// Edits: PATCH of a job's name, note and tags (spec and result are immutable), and the purge of
// finished jobs.
#include "jobs/store/edits.hpp"

#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

#include "jobs/store/sql_query.hpp"
#include "jobs/store/store_rows.hpp"
#include "jobs/store/tokens.hpp"

namespace cablessail::jobs {

PatchOutcome UpdateJobIn(Connection& db, const std::string& id, const Scope& scope,
                         const JobPatch& patch, std::optional<std::int64_t> if_version,
                         const std::optional<std::string>& owner, const std::string& actor) {
  PatchOutcome out{PatchOutcome::Status::kNotFound, std::nullopt};
  auto job = SelectJob(db, id, scope);
  if (!job) return out;
  out.job = job;
  if (owner && job->created_by != *owner) {
    out.status = PatchOutcome::Status::kForbidden;
    return out;
  }
  if (if_version && *if_version != job->version) {
    out.status = PatchOutcome::Status::kPreconditionFailed;
    return out;
  }
  nlohmann::json changed = nlohmann::json::array();
  if (patch.name) {
    db.Prepare("UPDATE jobs SET name = ?1 WHERE seq = ?2")
        .Bind(1, *patch.name)
        .Bind(2, job->seq)
        .Run();
    changed.push_back("name");
  }
  if (patch.note) {
    db.Prepare("UPDATE jobs SET note = ?1 WHERE seq = ?2")
        .Bind(1, *patch.note)
        .Bind(2, job->seq)
        .Run();
    changed.push_back("note");
  }
  if (patch.tags) {
    db.Prepare("UPDATE jobs SET tags = ?1 WHERE seq = ?2")
        .Bind(1, nlohmann::json(*patch.tags).dump())
        .Bind(2, job->seq)
        .Run();
    ReplaceTags(db, job->seq, *patch.tags);
    changed.push_back("tags");
  }
  db.Prepare("UPDATE jobs SET version = version + 1 WHERE seq = ?1").Bind(1, job->seq).Run();
  AuditIn(db, {0, "", actor, job->project, "edit", id, changed.dump()});
  out.job = SelectJob(db, id, scope);
  out.status = PatchOutcome::Status::kUpdated;
  return out;
}

void PurgeIn(Connection& db, const PurgeOptions& o, std::vector<std::string>& ids,
             std::vector<std::string>& artifact_files) {
  Sql sql("SELECT seq, id, project FROM jobs WHERE state IN " +
          SqlStates({JobState::kSucceeded, JobState::kFailed, JobState::kCancelled}));
  sql.Add(" AND finished_at < ?", o.finished_before);
  if (o.keep_tagged) sql.Add(" AND tags = '[]' AND note IS NULL");
  AddScope(sql, o.scope);
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  std::vector<std::tuple<std::int64_t, std::string, std::string>> rows;
  while (s.Step()) rows.emplace_back(s.Int(0), s.Text(1), s.Text(2));
  std::map<std::string, int> per_project;
  for (const auto& [seq, id, project] : rows) {
    ids.push_back(id);
    ++per_project[project];
    if (o.dry_run) continue;
    db.Prepare("DELETE FROM result_numbers WHERE job_seq = ?1").Bind(1, seq).Run();
    auto artifact = db.Prepare(
        "SELECT artifact FROM results WHERE job_seq = ?1 AND artifact "
        "IS NOT NULL");
    if (artifact.Bind(1, seq).Step()) artifact_files.push_back(artifact.Text(0));
    db.Prepare("DELETE FROM results WHERE job_seq = ?1").Bind(1, seq).Run();
    db.Prepare("DELETE FROM job_tags WHERE job_seq = ?1").Bind(1, seq).Run();
    db.Prepare("DELETE FROM jobs WHERE seq = ?1").Bind(1, seq).Run();
  }
  if (o.dry_run) return;
  for (const auto& [project, n] : per_project) {
    AuditIn(db, {0, "", o.actor, project, "purge", std::to_string(n) + " job(s)",
                 "finished before " + o.finished_before + (o.keep_tagged ? ", kept tagged" : "")});
  }
}

}  // namespace cablessail::jobs
