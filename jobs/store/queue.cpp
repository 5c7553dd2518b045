// The queue's SQL: every write that ends a job is conditional on still holding its lease, so a
// worker that lost its job can never write a second result (README "Design": leases).
#include "jobs/store/queue.hpp"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "jobs/store/store_rows.hpp"
#include "jobs/store/tokens.hpp"

namespace cablessail::jobs {
namespace {

// Idempotency keys are per project and user: another team's key can never replay into their job.
std::string ScopedKey(const NewJob& job) {
  return job.project + "\n" + job.created_by + "\n" + *job.idempotency_key;
}

// Sweeps with queued children that already run max_parallel of them: their children wait.
const std::string& SaturatedSweepsSql() {
  static const std::string sql =
      "SELECT s.id FROM sweeps s WHERE s.max_parallel IS NOT NULL AND EXISTS (SELECT 1 FROM jobs "
      "q WHERE q.sweep_id = s.id AND q.state = " +
      SqlState(JobState::kQueued) +
      ") AND s.max_parallel <= (SELECT COUNT(*) FROM jobs c WHERE c.sweep_id = s.id AND c.state "
      "= " +
      SqlState(JobState::kRunning) + ")";
  return sql;
}

// Moves a running job held by `owner` to a final state, with its collected columns and its final
// live report (if any); its seq, or nullopt if the lease was lost. The row is found by id first
// and updated by seq without RETURNING: SQLite runs RETURNING as a trigger, which made this update
// cost about four times its own work (docs/benchmarks.md, "Where the writer's time went").
std::optional<std::int64_t> EndRunningJob(Connection& db, const Store::Finish& f,
                                          const std::string& owner) {
  std::optional<std::int64_t> seq;
  {
    auto find = db.Prepare("SELECT seq FROM jobs WHERE id = ?1");
    find.Bind(1, f.id);
    if (find.Step()) seq = find.Int(0);
    find.Run();
  }
  if (!seq) return std::nullopt;
  static const std::string sql =
      "UPDATE jobs SET state = ?1, finished_at = ?2, error = ?3, lease_owner = NULL, "
      "progress = CASE WHEN ?1 = " +
      SqlState(JobState::kSucceeded) +
      " THEN 1 ELSE progress END, collected = COALESCE(?6, collected), live = COALESCE(?7, live), "
      "version = version + 1 WHERE seq = ?4 AND lease_owner = ?5 AND state = " +
      SqlState(JobState::kRunning);
  auto s = db.Prepare(sql);
  s.Bind(1, std::string(StateName(f.state)))
      .Bind(2, Rfc3339Now())
      .Bind(3, f.error)
      .Bind(4, *seq)
      .Bind(5, owner)
      .Bind(6, f.collected)
      .Bind(7, f.live);
  s.Run();
  if (db.Changes() != 1) return std::nullopt;
  return seq;
}

bool RequeueIn(Connection& db, const std::string& id, const std::string& owner) {
  static const std::string sql = "UPDATE jobs SET state = " + SqlState(JobState::kQueued) +
                                 ", attempt = attempt - 1, lease_owner = NULL, "
                                 "started_at = NULL, progress = 0, live = NULL, version = version "
                                 "+ 1 WHERE id = ?1 AND lease_owner = ?2 AND state = " +
                                 SqlState(JobState::kRunning);
  auto s = db.Prepare(sql);
  s.Bind(1, id).Bind(2, owner).Run();
  return db.Changes() == 1;
}

void CollectNumbers(const nlohmann::json& v, const std::string& pointer,
                    Store::ResultNumbers& out) {
  if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (IsIndexableKey(it.key())) CollectNumbers(it.value(), pointer + "/" + it.key(), out);
    }
  } else if (v.is_number()) {
    out.emplace_back(pointer, v.get<double>());
  } else if (v.is_boolean()) {
    out.emplace_back(pointer, v.get<bool>() ? 1.0 : 0.0);
  }
}

// `job_seq`: the results row's rowid (its INTEGER PRIMARY KEY), so no lookup per number.
void IndexResultNumbers(Connection& db, std::int64_t job_seq, const Store::ResultNumbers& numbers) {
  for (const auto& [pointer, value] : numbers) {
    db.Prepare("INSERT OR IGNORE INTO result_numbers (pointer, value, job_seq) VALUES (?1, ?2, ?3)")
        .Bind(1, pointer)
        .Bind(2, value)
        .Bind(3, job_seq)
        .Run();
  }
}

}  // namespace

InsertOutcome InsertJobIn(Connection& db, const NewJob& job) {
  InsertOutcome outcome{InsertOutcome::Status::kCreated, {}};
  if (job.idempotency_key) {
    auto s = db.Prepare(std::string("SELECT ") + kJobColumns +
                        ", request_hash FROM jobs WHERE idempotency_key = ?1");
    s.Bind(1, ScopedKey(job));
    if (s.Step()) {
      outcome.job = ReadJob(s);
      outcome.status = s.Text(kJobColumnCount) == job.request_hash
                           ? InsertOutcome::Status::kExisting
                           : InsertOutcome::Status::kKeyConflict;
      return outcome;
    }
  }
  nlohmann::json tags = job.tags;
  static const std::string sql =
      "INSERT INTO jobs (id, kind, state, spec, spec_hash, engine_version, name, tags, "
      "created_at, timeout_s, idempotency_key, request_hash, project, created_by, executor) "
      "VALUES (?1, ?2, " +
      SqlState(JobState::kQueued) + ", ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)";
  auto s = db.Prepare(sql);
  const std::string id = NewJobId();
  s.Bind(1, id)
      .Bind(2, job.kind)
      .Bind(3, job.spec)
      .Bind(4, job.spec_hash)
      .Bind(5, job.engine_version)
      .Bind(6, job.name)
      .Bind(7, tags.dump())
      .Bind(8, Rfc3339Now())
      .Bind(9, job.timeout_s)
      .Bind(10, job.idempotency_key ? std::optional<std::string>(ScopedKey(job)) : std::nullopt)
      .Bind(11, job.request_hash)
      .Bind(12, job.project)
      .Bind(13, job.created_by)
      .Bind(14, job.executor);
  s.Run();
  const std::int64_t seq = sqlite3_last_insert_rowid(db.raw());
  ReplaceTags(db, seq, job.tags);
  AuditIn(db, {0, "", job.created_by, job.project, "submit", id, job.kind});
  outcome.job = *SelectJob(db, id, Scope::All());
  return outcome;
}

namespace {

const std::string& ClaimableSql() {
  static const std::string sql = "state = " + SqlState(JobState::kQueued) +
                                 " AND executor = 'local' AND (sweep_id IS NULL OR sweep_id NOT "
                                 "IN (" +
                                 SaturatedSweepsSql() + "))";
  return sql;
}

}  // namespace

std::optional<JobRecord> ClaimIn(Connection& db, const std::string& owner, double lease_s) {
  // Three statements rather than one UPDATE ... RETURNING: SQLite runs RETURNING as a trigger,
  // which costs more than the claim itself (see EndRunningJob). One transaction: nothing can
  // take the job between the pick and the update.
  static const std::string pick =
      "SELECT seq FROM jobs WHERE " + ClaimableSql() + " ORDER BY seq LIMIT 1";
  std::optional<std::int64_t> seq;
  {
    auto s = db.Prepare(pick);
    if (s.Step()) seq = s.Int(0);
  }
  if (!seq) return std::nullopt;
  static const std::string claim = "UPDATE jobs SET state = " + SqlState(JobState::kRunning) +
                                   ", attempt = attempt + 1, started_at = ?1, lease_owner = ?2, "
                                   "lease_expires_at = ?3, version = version + 1 WHERE seq = ?4";
  db.Prepare(claim)
      .Bind(1, Rfc3339Now())
      .Bind(2, owner)
      .Bind(3, UnixNow() + lease_s)
      .Bind(4, *seq)
      .Run();
  static const std::string read =
      std::string("SELECT ") + kJobColumns + " FROM jobs WHERE seq = ?1";
  auto s = db.Prepare(read);
  s.Bind(1, *seq);
  if (!s.Step()) return std::nullopt;
  return ReadJob(s);
}

std::vector<JobRecord> ClaimBatchIn(Connection& db, const std::string& owner, double lease_s,
                                    int max_claims, int min_claimable,
                                    const std::function<void(const JobRecord&)>& on_claim) {
  std::vector<JobRecord> claimed;
  if (max_claims <= 0 || min_claimable <= 0) return claimed;
  int take = 1;
  if (max_claims > 1 || min_claimable > 1) {
    // At most one min_claimable-th of the jobs waiting: the others are left for the idle
    // workers (the count stops at what could be taken: no scan of a long queue).
    static const std::string count_sql =
        "SELECT count(*) FROM (SELECT 1 FROM jobs WHERE " + ClaimableSql() + " LIMIT ?1)";
    auto count = db.Prepare(count_sql);
    count.Bind(1, static_cast<std::int64_t>(max_claims) * min_claimable);
    const std::int64_t waiting = count.Step() ? count.Int(0) : 0;
    count.Run();
    take = static_cast<int>(std::min<std::int64_t>(max_claims, waiting / min_claimable));
  }
  // One job at a time: each claim sees the last, so a sweep's max_parallel holds within a batch.
  for (int i = 0; i < take; ++i) {
    auto job = ClaimIn(db, owner, lease_s);
    if (!job) break;
    if (on_claim) on_claim(*job);
    claimed.push_back(std::move(*job));
  }
  return claimed;
}

std::vector<std::string> HeartbeatIn(Connection& db, const std::string& owner,
                                     const std::map<std::string, double>& progress, double lease_s,
                                     const std::map<std::string, std::string>& live,
                                     const std::set<std::string>& check_only) {
  // The row is read first and updated by seq, without RETURNING (see EndRunningJob).
  static const std::string find =
      "SELECT seq, cancel_requested FROM jobs WHERE id = ?1 AND "
      "lease_owner = ?2 AND state = " +
      SqlState(JobState::kRunning);
  static const std::string renew =
      "UPDATE jobs SET lease_expires_at = ?1, progress = ?2, live = COALESCE(?4, live), "
      "version = version + (progress <> ?2 OR (?4 IS NOT NULL AND live IS NOT ?4)) WHERE seq = ?3";
  std::vector<std::string> cancel;
  for (const auto& [id, fraction] : progress) {
    std::int64_t seq = 0;
    {
      auto s = db.Prepare(find);
      s.Bind(1, id).Bind(2, owner);
      if (!s.Step()) continue;  // not ours any more
      seq = s.Int(0);
      if (s.Int(1) != 0) cancel.push_back(id);
    }
    if (check_only.count(id) != 0) continue;
    auto s = db.Prepare(renew);
    s.Bind(1, UnixNow() + lease_s).Bind(2, fraction).Bind(3, seq);
    const auto it = live.find(id);
    s.Bind(4, it == live.end() ? std::optional<std::string>() : it->second);
    s.Run();
  }
  return cancel;
}

bool FinishIn(Connection& db, const Store::Finish& f, const std::string& owner) {
  if (f.state == JobState::kQueued) return RequeueIn(db, f.id, owner);
  const auto seq = EndRunningJob(db, f, owner);
  if (!seq) return false;
  if (f.artifact) {
    auto s = db.Prepare(
        "INSERT INTO results (job_seq, result, artifact, artifact_bytes, artifact_sha256) "
        "VALUES (?4, '{}', ?1, ?2, ?3)");
    s.Bind(1, f.artifact->file).Bind(2, f.artifact->bytes).Bind(3, f.artifact->sha256);
    s.Bind(4, *seq).Run();
    IndexResultNumbers(db, sqlite3_last_insert_rowid(db.raw()), f.numbers.value());
  } else if (f.result) {
    auto s = db.Prepare("INSERT INTO results (job_seq, result) VALUES (?2, ?1)");
    s.Bind(1, *f.result).Bind(2, *seq).Run();
    IndexResultNumbers(db, sqlite3_last_insert_rowid(db.raw()),
                       f.numbers ? *f.numbers : ResultNumbersOf(nlohmann::json::parse(*f.result)));
  }
  return true;
}

Store::ResultNumbers ResultNumbersOf(const nlohmann::json& result) {
  Store::ResultNumbers numbers;
  CollectNumbers(result, "", numbers);
  return numbers;
}

CancelOutcome RequestCancelIn(Connection& db, const std::string& id, const Scope& scope,
                              const std::optional<std::string>& owner, const std::string& actor) {
  auto job = SelectJob(db, id, scope);
  if (!job) return CancelOutcome::kNotFound;
  if (owner && job->created_by != *owner) return CancelOutcome::kForbidden;
  CancelOutcome outcome = CancelOutcome::kFinished;
  if (job->state == JobState::kQueued) {
    static const std::string sql = "UPDATE jobs SET state = " + SqlState(JobState::kCancelled) +
                                   ", finished_at = ?1, version = version + 1 WHERE id = ?2";
    db.Prepare(sql).Bind(1, Rfc3339Now()).Bind(2, id).Run();
    outcome = CancelOutcome::kCancelled;
  } else if (job->state == JobState::kRunning) {
    auto s =
        db.Prepare("UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE id = ?1");
    s.Bind(1, id).Run();
    outcome = CancelOutcome::kRequested;
  } else {
    return CancelOutcome::kFinished;
  }
  AuditIn(db, {0, "", actor, job->project, "cancel", id, ""});
  return outcome;
}

std::pair<int, int> RecoverExpiredIn(Connection& db, int max_attempts) {
  std::pair<int, int> counts{0, 0};
  const double now = UnixNow();
  nlohmann::json problem = {{"type", "urn:cablessail:problem:worker-lost"},
                            {"title", "Job failed"},
                            {"status", 500},
                            {"detail", "the worker running this job was lost " +
                                           std::to_string(max_attempts) + " time(s); giving up"},
                            {"errors", nlohmann::json::array()},
                            {"reason", "worker_lost"}};
  static const std::string fail_sql =
      "UPDATE jobs SET state = " + SqlState(JobState::kFailed) +
      ", finished_at = ?1, error = ?2, lease_owner = NULL, version = version + 1 WHERE state = " +
      SqlState(JobState::kRunning) + " AND lease_expires_at < ?3 AND attempt >= ?4";
  auto fail = db.Prepare(fail_sql);
  fail.Bind(1, Rfc3339Now()).Bind(2, problem.dump()).Bind(3, now).Bind(4, max_attempts).Run();
  counts.second = static_cast<int>(db.Changes());
  static const std::string requeue_sql =
      "UPDATE jobs SET state = " + SqlState(JobState::kQueued) +
      ", lease_owner = NULL, started_at = NULL, progress = 0, live = NULL, version = version + 1 "
      "WHERE state = " +
      SqlState(JobState::kRunning) + " AND lease_expires_at < ?1";
  auto requeue = db.Prepare(requeue_sql);
  requeue.Bind(1, now).Run();
  counts.first = static_cast<int>(db.Changes());
  return counts;
}

}  // namespace cablessail::jobs
