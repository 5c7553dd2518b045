// The schema, one migration per version. The shipped entries are history and are never edited,
// so their state names stay literal (the CHECK of migration 1 is what kJobStateNames must match;
// tests/jobs/test_store.cpp checks it).
#include "jobs/store/migrations.hpp"

#include <iterator>
#include <string>

namespace cablessail::jobs {
namespace {

// Each entry moves the schema one version up; never edit a shipped entry, append a new one.
const char* const kMigrations[] = {
    R"SQL(
CREATE TABLE jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  state TEXT NOT NULL CHECK (state IN ('queued','running','succeeded','failed','cancelled')),
  progress REAL NOT NULL DEFAULT 0,
  spec TEXT NOT NULL,
  spec_hash TEXT NOT NULL,
  engine_version TEXT NOT NULL,
  name TEXT,
  tags TEXT NOT NULL DEFAULT '[]',
  created_at TEXT NOT NULL,
  started_at TEXT,
  finished_at TEXT,
  attempt INTEGER NOT NULL DEFAULT 0,
  error TEXT,
  lease_owner TEXT,
  lease_expires_at REAL NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  timeout_s REAL NOT NULL,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT,
  version INTEGER NOT NULL DEFAULT 1
);
CREATE INDEX jobs_by_state ON jobs(state, seq);
CREATE INDEX jobs_by_kind ON jobs(kind, seq);
CREATE TABLE job_tags (
  tag TEXT NOT NULL,
  job_seq INTEGER NOT NULL REFERENCES jobs(seq),
  PRIMARY KEY (tag, job_seq)
) WITHOUT ROWID;
CREATE TABLE results (
  job_seq INTEGER PRIMARY KEY REFERENCES jobs(seq),
  result TEXT NOT NULL
);
)SQL",
    // 2: sweeps. A sweep row keeps its definition; its points are ordinary jobs that name it.
    R"SQL(
CREATE TABLE sweeps (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  id TEXT NOT NULL UNIQUE,
  kind TEXT NOT NULL,
  name TEXT,
  tags TEXT NOT NULL DEFAULT '[]',
  definition TEXT NOT NULL,
  points INTEGER NOT NULL,
  max_parallel INTEGER,
  created_at TEXT NOT NULL,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  idempotency_key TEXT UNIQUE,
  request_hash TEXT,
  version INTEGER NOT NULL DEFAULT 1
);
CREATE TABLE sweep_tags (
  tag TEXT NOT NULL,
  sweep_seq INTEGER NOT NULL REFERENCES sweeps(seq),
  PRIMARY KEY (tag, sweep_seq)
) WITHOUT ROWID;
ALTER TABLE jobs ADD COLUMN sweep_id TEXT;
ALTER TABLE jobs ADD COLUMN sweep_index INTEGER;
ALTER TABLE jobs ADD COLUMN sweep_point TEXT;
ALTER TABLE jobs ADD COLUMN collected TEXT;
ALTER TABLE jobs ADD COLUMN reused_from TEXT;
CREATE UNIQUE INDEX jobs_by_sweep ON jobs(sweep_id, sweep_index) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_by_sweep_state ON jobs(sweep_id, state) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_succeeded_by_hash ON jobs(spec_hash, engine_version) WHERE state = 'succeeded';
)SQL",
    // 3: live progress of a running job: {"phase": ..., kind-specific numbers}, JSON text.
    "ALTER TABLE jobs ADD COLUMN live TEXT;",
    // 4: team server (issue 11): every job belongs to a project and records who created it; API
    // tokens (hashes only) and an audit trail.
    R"SQL(
ALTER TABLE jobs ADD COLUMN project TEXT NOT NULL DEFAULT 'default';
ALTER TABLE jobs ADD COLUMN created_by TEXT NOT NULL DEFAULT 'local';
ALTER TABLE jobs ADD COLUMN note TEXT;
CREATE INDEX jobs_by_project ON jobs(project, seq);
CREATE INDEX jobs_by_creator ON jobs(created_by, seq);
CREATE INDEX jobs_by_spec_hash ON jobs(spec_hash, seq);
CREATE TABLE tokens (
  id TEXT PRIMARY KEY,
  hash TEXT NOT NULL UNIQUE,
  user TEXT NOT NULL,
  project TEXT NOT NULL,
  role TEXT NOT NULL CHECK (role IN ('reader','writer','admin')),
  created_at TEXT NOT NULL,
  revoked_at TEXT
);
CREATE TABLE audit (
  seq INTEGER PRIMARY KEY AUTOINCREMENT,
  at TEXT NOT NULL,
  actor TEXT NOT NULL,
  project TEXT NOT NULL,
  action TEXT NOT NULL,
  target TEXT NOT NULL,
  detail TEXT NOT NULL DEFAULT ''
);
CREATE INDEX audit_by_project ON audit(project, seq);
-- Numeric (and boolean as 1/0) result leaves reached through object keys only, by JSON pointer:
-- the index behind typed result filters (where=/result/x<90) so they need not parse every result.
CREATE TABLE result_numbers (
  pointer TEXT NOT NULL,
  value REAL NOT NULL,
  job_seq INTEGER NOT NULL REFERENCES jobs(seq),
  PRIMARY KEY (pointer, value, job_seq)
) WITHOUT ROWID;
CREATE INDEX result_numbers_by_job ON result_numbers(job_seq);
INSERT OR IGNORE INTO result_numbers (pointer, value, job_seq)
  SELECT '/' || replace(replace(substr(t.fullkey, 3), '"', ''), '.', '/'),
         CASE t.type WHEN 'true' THEN 1 WHEN 'false' THEN 0 ELSE t.value END, r.job_seq
  FROM results r, json_tree(r.result) t
  WHERE t.type IN ('integer', 'real', 'true', 'false') AND t.fullkey GLOB '$.[A-Za-z_"]*'
    AND NOT t.fullkey GLOB '*[^A-Za-z0-9_."$]*';
)SQL",
    // 5: sweeps belong to a project and record who created them, like jobs.
    R"SQL(
ALTER TABLE sweeps ADD COLUMN project TEXT NOT NULL DEFAULT 'default';
ALTER TABLE sweeps ADD COLUMN created_by TEXT NOT NULL DEFAULT 'local';
CREATE INDEX sweeps_by_project ON sweeps(project, seq);
)SQL",
    // 6: keys are stored scoped by project and creator since 4 (ScopedKey); keys written before
    // it are scoped as their rows' owner, so an old client's retry still replays its job.
    R"SQL(
UPDATE jobs SET idempotency_key = project || char(10) || created_by || char(10) || idempotency_key
 WHERE idempotency_key IS NOT NULL AND instr(idempotency_key, char(10)) = 0;
)SQL",
    // 7: a sweep's counts (GET /v1/sweeps/{id}, polled by scripts and the dashboard) come from
    // this index alone, without reading each child's row (spec and all).
    R"SQL(
DROP INDEX jobs_by_sweep_state;
CREATE INDEX jobs_by_sweep_state ON jobs(sweep_id, state, progress, reused_from, started_at,
  finished_at) WHERE sweep_id IS NOT NULL;
)SQL",
    // 8: executors (issue 15). Which executor runs a job (local workers claim only 'local'
    // rows); for Slurm the folder of its spec/result files under the shared directory and its
    // Slurm id ("<array job>_<task>", or "<job>" for a single batch job), so a restart
    // re-attaches to what it had submitted instead of submitting it again.
    R"SQL(
ALTER TABLE jobs ADD COLUMN executor TEXT NOT NULL DEFAULT 'local';
ALTER TABLE jobs ADD COLUMN slurm_submission TEXT;
ALTER TABLE jobs ADD COLUMN slurm_job_id TEXT;
CREATE INDEX jobs_by_executor ON jobs(executor, state, seq) WHERE executor <> 'local';
CREATE INDEX jobs_by_slurm_submission ON jobs(slurm_submission) WHERE slurm_submission IS NOT NULL;
CREATE INDEX jobs_by_slurm_job_id ON jobs(slurm_job_id) WHERE slurm_job_id IS NOT NULL;
)SQL",
    // 9: result artifacts (issue 13). A result over --result-inline-bytes lives in a file beside
    // the database; its row keeps '{}' as `result` and names the file, its size and SHA-256.
    R"SQL(
ALTER TABLE results ADD COLUMN artifact TEXT;
ALTER TABLE results ADD COLUMN artifact_bytes INTEGER;
ALTER TABLE results ADD COLUMN artifact_sha256 TEXT;
)SQL",
};

}  // namespace

int LatestMigration() { return static_cast<int>(std::size(kMigrations)); }

int Migrate(Connection& db) {
  auto s = db.Prepare("PRAGMA user_version");
  s.Step();
  int version = static_cast<int>(s.Int(0));
  s.Run();  // done with it: an active statement would lock the tables a migration drops
  const int latest = LatestMigration();
  if (version > latest) {
    throw SqliteError("database schema version " + std::to_string(version) +
                      " is newer than this server knows (" + std::to_string(latest) + ")");
  }
  for (; version < latest; ++version) {
    db.Exec("BEGIN IMMEDIATE");
    try {
      db.Exec(kMigrations[version]);
      db.Exec("PRAGMA user_version=" + std::to_string(version + 1));
      db.Exec("COMMIT");
    } catch (...) {
      db.Exec("ROLLBACK");
      throw;
    }
  }
  return version;
}

}  // namespace cablessail::jobs
