// The store's sweep half: a sweep row and its children written in one transaction, its counts,
// its table, cancel and retry. The children are ordinary job rows (same lease, heartbeat and
// recovery), so a crash mid-sweep loses nothing and a restart simply goes on claiming them.
#include <nlohmann/json.hpp>

#include "jobs/store/store.hpp"
#include "jobs/store/store_rows.hpp"

namespace cablessail::jobs {
namespace {

constexpr const char* kSweepColumns =
    "s.seq, s.id, s.kind, s.definition, s.created_at, s.name, s.tags, s.points, "
    "s.cancel_requested, s.project, s.created_by";

SweepRecord ReadSweepRow(const Statement& s) {
  SweepRecord r;
  r.seq = s.Int(0);
  r.id = s.Text(1);
  r.kind = s.Text(2);
  r.definition = s.Text(3);
  r.created_at = s.Text(4);
  r.name = s.OptText(5);
  r.tags = s.Text(6);
  r.points = static_cast<int>(s.Int(7));
  r.cancel_requested = s.Int(8) != 0;
  r.project = s.Text(9);
  r.created_by = s.Text(10);
  return r;
}

SweepCounts CountChildren(Connection& db, const std::string& id) {
  SweepCounts c;
  auto s = db.Prepare(
      "SELECT state, COUNT(*), SUM(progress), SUM(reused_from IS NOT NULL), "
      "AVG(CASE WHEN reused_from IS NULL AND started_at IS NOT NULL AND finished_at IS NOT NULL "
      "THEN (julianday(finished_at) - julianday(started_at)) * 86400.0 END), MAX(finished_at) "
      "FROM jobs WHERE sweep_id = ?1 GROUP BY state");
  s.Bind(1, id);
  double weighted_s = 0.0;
  std::int64_t timed = 0;
  while (s.Step()) {
    const JobState state = StoredState(s.Text(0));
    const std::int64_t n = s.Int(1);
    switch (state) {
      case JobState::kQueued:
        c.queued = n;
        break;
      case JobState::kRunning:
        c.running = n;
        c.running_progress = s.Real(2);
        break;
      case JobState::kSucceeded:
        c.succeeded = n;
        break;
      case JobState::kFailed:
        c.failed = n;
        break;
      case JobState::kCancelled:
        c.cancelled = n;
        break;
    }
    c.reused += s.Int(3);
    if (!s.IsNull(4) && state != JobState::kRunning) {
      const std::int64_t ran = n - s.Int(3);
      weighted_s += s.Real(4) * static_cast<double>(ran);
      timed += ran;
    }
    if (!s.IsNull(5) && (!c.last_finished_at || s.Text(5) > *c.last_finished_at)) {
      c.last_finished_at = s.Text(5);
    }
  }
  if (timed > 0) c.mean_child_s = weighted_s / static_cast<double>(timed);
  return c;
}

std::optional<SweepRecord> SelectSweep(Connection& db, const std::string& id, const Scope& scope) {
  auto s = db.Prepare(std::string("SELECT ") + kSweepColumns +
                      " FROM sweeps s WHERE s.id = ?1 AND (?2 IS NULL OR s.project = ?2)");
  s.Bind(1, id).Bind(2, scope.project);
  if (!s.Step()) return std::nullopt;
  SweepRecord r = ReadSweepRow(s);
  r.counts = CountChildren(db, id);
  return r;
}

void InsertChildren(Connection& db, const std::string& sweep_id, const NewSweep& sweep,
                    const std::string& kind) {
  const auto& children = sweep.children;
  // A reused child is succeeded at once (it links to its source's result).
  static const std::string kInsert =
      "INSERT INTO jobs (id, kind, state, spec, spec_hash, engine_version, created_at, timeout_s, "
      "sweep_id, sweep_index, sweep_point, reused_from, collected, progress, started_at, "
      "finished_at, project, created_by, executor) VALUES (?1, ?2, CASE WHEN ?11 IS NULL THEN " +
      SqlState(JobState::kQueued) + " ELSE " + SqlState(JobState::kSucceeded) +
      " END, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, CASE WHEN ?11 IS NULL THEN 0 ELSE 1 END, "
      "CASE WHEN ?11 IS NULL THEN NULL ELSE ?6 END, CASE WHEN ?11 IS NULL THEN NULL ELSE ?6 END, "
      "?13, ?14, ?15)";
  const std::string now = Rfc3339Now();
  for (const auto& c : children) {
    auto s = db.Prepare(kInsert);  // cached: reset and cleared for each row
    s.Bind(1, NewJobId())
        .Bind(2, kind)
        .Bind(3, c.spec)
        .Bind(4, c.spec_hash)
        .Bind(5, sweep.engine_version)
        .Bind(6, now)
        .Bind(7, sweep.timeout_s)
        .Bind(8, sweep_id)
        .Bind(9, c.index)
        .Bind(10, c.point)
        .Bind(11, c.reused_from)
        .Bind(12, c.collected)
        .Bind(13, sweep.project)
        .Bind(14, sweep.created_by)
        .Bind(15, sweep.executor);
    s.Run();
  }
}

// The sweep's own cancel flag: set by cancel, cleared by retry and extend.
void MarkCancelRequested(Connection& db, const std::string& id, bool requested) {
  auto s =
      db.Prepare("UPDATE sweeps SET cancel_requested = ?1, version = version + 1 WHERE id = ?2");
  s.Bind(1, requested ? 1 : 0).Bind(2, id).Run();
}

}  // namespace

SweepInsertOutcome Store::InsertSweep(const NewSweep& sweep) {
  SweepInsertOutcome outcome{SweepInsertOutcome::Status::kCreated, std::nullopt};
  Write([&](Connection& db) {
    if (sweep.idempotency_key) {
      auto s =
          db.Prepare("SELECT id, request_hash, project FROM sweeps WHERE idempotency_key = ?1");
      s.Bind(1, *sweep.idempotency_key);
      if (s.Step()) {
        // A key another project used is a conflict, never a look at that project's sweep.
        const bool same = s.Text(1) == sweep.request_hash && s.Text(2) == sweep.project;
        outcome.status =
            same ? SweepInsertOutcome::Status::kExisting : SweepInsertOutcome::Status::kKeyConflict;
        const std::string existing = s.Text(0);
        if (same) outcome.sweep = SelectSweep(db, existing, Scope::All());
        return;
      }
    }
    const std::string id = NewId('s');
    auto s = db.Prepare(
        "INSERT INTO sweeps (id, kind, name, tags, definition, points, max_parallel, created_at, "
        "idempotency_key, request_hash, project, created_by) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
        "?8, ?9, ?10, ?11, ?12)");
    s.Bind(1, id)
        .Bind(2, sweep.kind)
        .Bind(3, sweep.name)
        .Bind(4, nlohmann::json(sweep.tags).dump())
        .Bind(5, sweep.definition)
        .Bind(6, sweep.points);
    if (sweep.max_parallel) {
      s.Bind(7, *sweep.max_parallel);
    } else {
      s.BindNull(7);
    }
    s.Bind(8, Rfc3339Now()).Bind(9, sweep.idempotency_key).Bind(10, sweep.request_hash);
    s.Bind(11, sweep.project).Bind(12, sweep.created_by);
    s.Run();
    const std::int64_t seq = sqlite3_last_insert_rowid(db.raw());
    for (const auto& tag : sweep.tags) {
      auto t = db.Prepare("INSERT OR IGNORE INTO sweep_tags (tag, sweep_seq) VALUES (?1, ?2)");
      t.Bind(1, tag).Bind(2, seq).Run();
    }
    InsertChildren(db, id, sweep, sweep.kind);
    outcome.sweep = SelectSweep(db, id, Scope::All());
  });
  return outcome;
}

bool Store::ExtendSweep(const std::string& id, int expected_points, const NewSweep& more) {
  bool extended = false;
  Write([&](Connection& db) {
    auto s = db.Prepare(
        "UPDATE sweeps SET definition = ?1, points = ?2, cancel_requested = 0, "
        "version = version + 1 WHERE id = ?3 AND points = ?4 RETURNING kind");
    s.Bind(1, more.definition).Bind(2, more.points).Bind(3, id).Bind(4, expected_points);
    if (!s.Step()) return;
    const std::string kind = s.Text(0);
    s.Run();
    InsertChildren(db, id, more, kind);
    extended = true;
  });
  return extended;
}

std::optional<SweepRecord> Store::GetSweep(const std::string& id, const Scope& scope) {
  return Read([&](Connection& db) { return SelectSweep(db, id, scope); });
}

std::optional<std::string> Store::SweepDefinitionText(const std::string& id) {
  return Read([&](Connection& db) -> std::optional<std::string> {
    auto s = db.Prepare("SELECT definition FROM sweeps WHERE id = ?1");
    s.Bind(1, id);
    if (!s.Step()) return std::nullopt;
    return s.Text(0);
  });
}

std::vector<SweepRecord> Store::ListSweeps(const ListFilter& f, const Scope& scope) {
  return Read([&](Connection& db) {
    std::string sql = std::string("SELECT ") + kSweepColumns + " FROM sweeps s WHERE 1=1";
    if (f.kind) sql += " AND s.kind = ?2";
    if (!f.tags.empty()) sql += " AND s.seq IN (SELECT sweep_seq FROM sweep_tags WHERE tag = ?3)";
    if (f.before_seq) sql += " AND s.seq < ?4";
    if (scope.project) sql += " AND s.project = ?6";
    sql += " ORDER BY s.seq DESC LIMIT ?5";
    auto s = db.Prepare(sql);
    if (f.kind) s.Bind(2, *f.kind);
    if (!f.tags.empty()) s.Bind(3, f.tags.front());
    if (f.before_seq) s.Bind(4, *f.before_seq);
    s.Bind(5, static_cast<std::int64_t>(f.limit));
    if (scope.project) s.Bind(6, *scope.project);
    std::vector<SweepRecord> out;
    while (s.Step()) out.push_back(ReadSweepRow(s));
    for (auto& r : out) r.counts = CountChildren(db, r.id);
    return out;
  });
}

std::vector<SweepTableRow> Store::SweepTable(const std::string& id) {
  return Read([&](Connection& db) {
    auto s = db.Prepare(
        "SELECT sweep_index, sweep_point, collected, state, json_extract(error, '$.reason'), id "
        "FROM jobs WHERE sweep_id = ?1 ORDER BY sweep_index");
    s.Bind(1, id);
    std::vector<SweepTableRow> rows;
    while (s.Step()) {
      rows.push_back({static_cast<int>(s.Int(0)), s.Text(1), StoredState(s.Text(3)), s.Text(5),
                      s.OptText(2), s.OptText(4)});
    }
    return rows;
  });
}

std::vector<std::string> Store::CancelSweep(const std::string& id) {
  std::vector<std::string> running;
  Write([&](Connection& db) {
    MarkCancelRequested(db, id, true);
    static const std::string kCancelQueued =
        "UPDATE jobs SET state = " + SqlState(JobState::kCancelled) +
        ", finished_at = ?1, version = version + 1 WHERE sweep_id = ?2 AND state = " +
        SqlState(JobState::kQueued);
    db.Prepare(kCancelQueued).Bind(1, Rfc3339Now()).Bind(2, id).Run();
    static const std::string kStopRunning =
        "UPDATE jobs SET cancel_requested = 1, version = version + 1 WHERE sweep_id = ?1 AND "
        "state = " +
        SqlState(JobState::kRunning) + " AND cancel_requested = 0 RETURNING id";
    auto live = db.Prepare(kStopRunning);
    live.Bind(1, id);
    while (live.Step()) running.push_back(live.Text(0));
  });
  return running;
}

int Store::RetrySweep(const std::string& id) {
  int requeued = 0;
  Write([&](Connection& db) {
    MarkCancelRequested(db, id, false);
    static const std::string kRetry =
        "UPDATE jobs SET state = " + SqlState(JobState::kQueued) +
        ", attempt = 0, error = NULL, started_at = NULL, finished_at = NULL, progress = 0, "
        "cancel_requested = 0, collected = NULL, lease_owner = NULL, version = version + 1 "
        "WHERE sweep_id = ?1 AND state IN " +
        SqlStates({JobState::kFailed, JobState::kCancelled});
    auto s = db.Prepare(kRetry);
    s.Bind(1, id).Run();
    requeued = static_cast<int>(db.Changes());
  });
  return requeued;
}

std::optional<ReusableResult> Store::FindReusable(const std::string& spec_hash,
                                                  const std::string& engine_version,
                                                  const std::string& project) {
  auto found = Read([&](Connection& db) -> std::optional<std::pair<std::string, StoredResult>> {
    // (the state a literal: the partial index jobs_succeeded_by_hash serves this query)
    static const std::string kReusable =
        std::string("SELECT j.id, ") + kStoredResultColumns +
        " FROM jobs j JOIN results r ON r.job_seq = j.seq WHERE j.spec_hash = ?1 AND "
        "j.engine_version = ?2 AND j.state = " +
        SqlState(JobState::kSucceeded) +
        " AND j.reused_from IS NULL AND j.project = ?3 ORDER BY j.seq DESC LIMIT 1";
    auto s = db.Prepare(kReusable);
    s.Bind(1, spec_hash).Bind(2, engine_version).Bind(3, project);
    if (!s.Step()) return std::nullopt;
    return std::pair{s.Text(0), StoredResultOf(s, 1)};
  });
  if (!found) return std::nullopt;
  auto& [job_id, stored] = *found;
  if (!stored.artifact) return ReusableResult{job_id, std::move(stored.text)};
  // (read outside the snapshot: an artifact never changes). A missing or damaged file is not
  // reused: the child computes its result again.
  auto text = artifacts_.Read(*stored.artifact);
  if (!text) return std::nullopt;
  return ReusableResult{job_id, std::move(*text)};
}

std::int64_t Store::QueuedSweepChildren(const std::string& project) {
  return Read([&](Connection& db) {
    static const std::string kQueued =
        "SELECT COUNT(*) FROM jobs WHERE state = " + SqlState(JobState::kQueued) +
        " AND sweep_id IS NOT NULL AND project = ?1";
    auto s = db.Prepare(kQueued);
    s.Bind(1, project);
    return s.Step() ? s.Int(0) : std::int64_t{0};
  });
}

}  // namespace cablessail::jobs
