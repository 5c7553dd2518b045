// The job row read into a JobRecord, its tags, and states spelled as SQL literals.
#include "jobs/store/store_rows.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "jobs/store/sql_query.hpp"

namespace cablessail::jobs {

const char* const kJobColumns =
    "seq, id, kind, state, progress, spec, spec_hash, engine_version, name, tags, created_at, "
    "started_at, finished_at, attempt, error, lease_owner, lease_expires_at, cancel_requested, "
    "timeout_s, version, sweep_id, sweep_index, reused_from, live, project, created_by, note, "
    "executor, slurm_job_id";

bool IsIndexableKey(std::string_view key) {
  if (key.empty() || std::isdigit(static_cast<unsigned char>(key[0]))) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

JobState StoredState(const std::string& text) {
  if (const auto state = ParseState(text)) return *state;
  throw std::runtime_error("the database holds a job in an unknown state '" + text + "'");
}

std::string SqlState(JobState state) {
  std::string out(1, '\'');  // appended, not "'" + name + "'": GCC 12 warns (-Wrestrict) on that
  out += StateName(state);
  out += '\'';
  return out;
}

std::string SqlStates(std::initializer_list<JobState> states) {
  std::string out = "(";
  for (JobState state : states) (out += out.size() > 1 ? ", " : "") += SqlState(state);
  return out + ")";
}

StoredResult StoredResultOf(const Statement& s, int first) {
  StoredResult stored;
  if (s.IsNull(first + 1)) {
    stored.text = s.Text(first);
  } else {
    stored.artifact = ArtifactRef{s.Text(first + 1), s.Text(first + 3), s.Int(first + 2)};
  }
  return stored;
}

JobRecord ReadJob(const Statement& s) {
  JobRecord r;
  r.seq = s.Int(0);
  r.id = s.Text(1);
  r.kind = s.Text(2);
  r.state = StoredState(s.Text(3));
  r.progress = s.Real(4);
  r.spec = s.Text(5);
  r.spec_hash = s.Text(6);
  r.engine_version = s.Text(7);
  r.name = s.OptText(8);
  r.tags = s.Text(9);
  r.created_at = s.Text(10);
  r.started_at = s.OptText(11);
  r.finished_at = s.OptText(12);
  r.attempt = static_cast<int>(s.Int(13));
  r.error = s.OptText(14);
  r.lease_owner = s.OptText(15);
  r.lease_expires_at = s.Real(16);
  r.cancel_requested = s.Int(17) != 0;
  r.timeout_s = s.Real(18);
  r.version = s.Int(19);
  r.sweep_id = s.OptText(20);
  r.sweep_index = s.IsNull(21) ? -1 : static_cast<int>(s.Int(21));
  r.reused_from = s.OptText(22);
  r.live = s.OptText(23);
  r.project = s.Text(24);
  r.created_by = s.Text(25);
  r.note = s.OptText(26);
  r.executor = s.Text(27);
  r.slurm_job_id = s.OptText(28);
  return r;
}

std::optional<JobRecord> SelectJob(Connection& db, const std::string& id, const Scope& scope) {
  Sql sql(std::string("SELECT ") + kJobColumns + " FROM jobs");
  sql.Add(" WHERE id = ?", id);
  AddScope(sql, scope);
  auto s = db.Prepare(sql.text());
  sql.BindAll(s);
  if (!s.Step()) return std::nullopt;
  return ReadJob(s);
}

void ReplaceTags(Connection& db, std::int64_t seq, const std::vector<std::string>& tags) {
  db.Prepare("DELETE FROM job_tags WHERE job_seq = ?1").Bind(1, seq).Run();
  for (const auto& tag : tags) {
    auto t = db.Prepare("INSERT OR IGNORE INTO job_tags (tag, job_seq) VALUES (?1, ?2)");
    t.Bind(1, tag).Bind(2, seq).Run();
  }
}

}  // namespace cablessail::jobs
