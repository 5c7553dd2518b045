// Search: the job listing's SQL built from a ListFilter (typed field filters, the result_numbers
// index, keyset and offset pages), stored results and counts by state.
#include "jobs/store/search.hpp"

#include <algorithm>
#include <set>
#include <variant>

#include "jobs/store/sql_query.hpp"
#include "jobs/store/store_rows.hpp"

namespace cablessail::jobs {
namespace {

// The operator, checked: it is spliced into SQL (values are always bound).
const std::string& Op(const FieldFilter& f) {
  static const auto& kOps = *new const std::set<std::string>{"=", "!=", "<", "<=", ">", ">="};
  if (!kOps.count(f.op)) throw SqliteError("unknown operator " + f.op);
  return f.op;
}

bool UsesNumberIndex(const FieldFilter& f) {
  return f.on_result && !f.index_pointer.empty() && std::holds_alternative<double>(f.value);
}

// A numeric result filter that matches at most this many jobs collects them into a set, which
// the newest-first scan then probes; one that matches more is checked job by job during that
// scan (an index seek each), which finds a page of matches after a few rows instead of first
// building a set of most of the store.
constexpr int kSetFilterMaxMatches = 2000;

bool MatchesBroadly(Connection& db, const FieldFilter& f) {
  auto s = db.Prepare(
      "SELECT count(*) FROM (SELECT 1 FROM result_numbers WHERE pointer = ?1 AND value " + Op(f) +
      " ?2 LIMIT ?3)");
  s.Bind(1, f.index_pointer).Bind(2, std::get<double>(f.value));
  s.Bind(3, static_cast<std::int64_t>(kSetFilterMaxMatches));
  const bool broad = s.Step() && s.Int(0) >= kSetFilterMaxMatches;
  s.Run();
  return broad;
}

void AddFieldFilter(Sql& sql, const FieldFilter& f, bool broad) {
  const std::string& op = Op(f);
  if (UsesNumberIndex(f)) {
    sql.Add(broad ? " AND EXISTS (SELECT 1 FROM result_numbers n WHERE n.job_seq = jobs.seq AND "
                    "n.pointer = ?"
                  : " AND seq IN (SELECT job_seq FROM result_numbers WHERE pointer = ?",
            f.index_pointer);
    sql.Add(std::string(broad ? " AND n.value " : " AND value ") + op + " ?)",
            std::get<double>(f.value));
    return;
  }
  sql.Add(f.on_result ? " AND json_extract(r.result, ?)" : " AND json_extract(spec, ?)", f.path);
  if (std::holds_alternative<std::monostate>(f.value)) {
    sql.Add(op == "!=" ? " IS NOT NULL" : " IS NULL");
  } else if (const auto* d = std::get_if<double>(&f.value)) {
    sql.Add(" " + op + " ?", *d);
  } else {
    sql.Add(" " + op + " ?", std::get<std::string>(f.value));
  }
}

bool NeedsResultJoin(const ListFilter& f, bool ordering_by_json) {
  return ordering_by_json || std::any_of(f.where.begin(), f.where.end(), [](const FieldFilter& w) {
           return w.on_result && !UsesNumberIndex(w);
         });
}

// The WHERE terms every listing shares: scope, columns, tags, name, times and field filters.
// `broad[i]`: where[i] is an indexed numeric filter that matches broadly (MatchesBroadly).
void AddJobFilters(Sql& sql, const ListFilter& f, const std::vector<bool>& broad) {
  AddScope(sql, f.scope);
  const auto eq = [&](const char* column, const std::optional<std::string>& v) {
    if (v) sql.Add(std::string(" AND ") + column + " = ?", *v);
  };
  if (f.state) eq("state", std::string(StateName(*f.state)));
  eq("kind", f.kind);
  eq("created_by", f.created_by);
  eq("project", f.project);
  eq("spec_hash", f.spec_hash);
  eq("sweep_id", f.sweep);
  for (const auto& tag : f.tags) {
    sql.Add(" AND seq IN (SELECT job_seq FROM job_tags WHERE tag = ?)", tag);
  }
  if (f.name_contains) sql.Add(" AND instr(lower(name), lower(?)) > 0", *f.name_contains);
  if (f.created_from) sql.Add(" AND created_at >= ?", *f.created_from);
  if (f.created_to) sql.Add(" AND created_at <= ?", *f.created_to);
  if (f.finished_from) sql.Add(" AND finished_at >= ?", *f.finished_from);
  if (f.finished_to) sql.Add(" AND finished_at <= ?", *f.finished_to);
  for (size_t i = 0; i < f.where.size(); ++i) AddFieldFilter(sql, f.where[i], broad[i]);
}

void AddPage(Sql& sql, std::int64_t limit, std::int64_t offset) {
  sql.Add(" LIMIT ?", limit);
  sql.Add(" OFFSET ?", offset);
}

Sql SearchSql(const ListFilter& f, const std::vector<bool>& broad) {
  Sql sql(std::string("SELECT ") + kJobColumns + " FROM jobs");
  if (NeedsResultJoin(f, f.order_result_path.has_value())) {
    sql.Add(" LEFT JOIN results r ON r.job_seq = jobs.seq");
  }
  sql.Add(" WHERE 1=1");
  AddJobFilters(sql, f, broad);
  const std::string dir = f.descending ? " DESC" : " ASC";
  if (f.order_result_path) {
    sql.Add(" ORDER BY (json_extract(r.result, ?) IS NULL)", *f.order_result_path);
    sql.Add(", json_extract(r.result, ?)" + dir, *f.order_result_path);
    sql.Add(", seq" + dir);
  } else if (!f.order_column.empty()) {
    static const auto& kColumns =
        *new const std::set<std::string>{"created_at", "started_at", "finished_at"};
    if (!kColumns.count(f.order_column)) throw SqliteError("cannot order by " + f.order_column);
    sql.Add(" ORDER BY (" + f.order_column + " IS NULL), " + f.order_column + dir + ", seq" + dir);
  } else {
    if (f.before_seq) sql.Add(" AND seq < ?", *f.before_seq);
    sql.Add(" ORDER BY seq DESC");
  }
  AddPage(sql, f.limit, f.offset);
  return sql;
}

// order_by an indexed result number, first part: the jobs that have a number there, walked in
// value order along the index (pointer, value, job_seq) itself, so a page costs its own rows and
// not a sort of the store. `count`: how many such jobs match instead.
Sql NumberOrderSql(const ListFilter& f, const std::vector<bool>& broad, bool count,
                   std::int64_t limit, std::int64_t offset) {
  Sql sql(std::string("SELECT ") + (count ? "count(*)" : kJobColumns) +
          " FROM result_numbers o CROSS JOIN jobs ON jobs.seq = o.job_seq");
  if (NeedsResultJoin(f, false)) sql.Add(" LEFT JOIN results r ON r.job_seq = jobs.seq");
  sql.Add(" WHERE o.pointer = ?", f.order_index_pointer);
  AddJobFilters(sql, f, broad);
  if (count) return sql;
  const std::string dir = f.descending ? " DESC" : " ASC";
  sql.Add(" ORDER BY o.value" + dir + ", o.job_seq" + dir);
  AddPage(sql, limit, offset);
  return sql;
}

// Second part: the jobs without a number there (another value, or none), ordered as before.
Sql NonNumberOrderSql(const ListFilter& f, const std::vector<bool>& broad, std::int64_t limit,
                      std::int64_t offset) {
  Sql sql(std::string("SELECT ") + kJobColumns +
          " FROM jobs LEFT JOIN results r ON r.job_seq = jobs.seq");
  sql.Add(
      " WHERE NOT EXISTS (SELECT 1 FROM result_numbers o WHERE o.job_seq = jobs.seq AND "
      "o.pointer = ?)",
      f.order_index_pointer);
  AddJobFilters(sql, f, broad);
  const std::string dir = f.descending ? " DESC" : " ASC";
  sql.Add(" ORDER BY (json_extract(r.result, ?) IS NULL)", *f.order_result_path);
  sql.Add(", json_extract(r.result, ?)" + dir, *f.order_result_path);
  sql.Add(", seq" + dir);
  AddPage(sql, limit, offset);
  return sql;
}

void AppendJobs(Connection& db, const Sql& sql, std::vector<JobRecord>& out) {
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  while (s.Step()) out.push_back(ReadJob(s));
}

}  // namespace

// Ordered by an indexed result number, numbers come first in the chosen direction, then the jobs
// whose value there is not a number, then those without one (so -/result/x lists the largest x
// first rather than strings).
std::vector<JobRecord> ListJobsIn(Connection& db, const ListFilter& f) {
  std::vector<bool> broad(f.where.size(), false);
  for (size_t i = 0; i < f.where.size(); ++i) {
    broad[i] = UsesNumberIndex(f.where[i]) && MatchesBroadly(db, f.where[i]);
  }
  std::vector<JobRecord> out;
  if (f.order_index_pointer.empty() || !f.order_result_path) {
    AppendJobs(db, SearchSql(f, broad), out);
    return out;
  }
  const std::int64_t limit = f.limit;
  AppendJobs(db, NumberOrderSql(f, broad, false, limit, f.offset), out);
  if (static_cast<std::int64_t>(out.size()) == limit) return out;
  // The numbered jobs ran out on this page: the rest of it comes from the others.
  std::int64_t numbered = f.offset + static_cast<std::int64_t>(out.size());
  if (out.empty() && f.offset > 0) {
    const Sql count = NumberOrderSql(f, broad, true, 0, 0);
    auto s = db.PrepareOnce(count.text());
    count.BindAll(s);
    numbered = s.Step() ? s.Int(0) : 0;
    s.Run();
  }
  const std::int64_t rest = limit - static_cast<std::int64_t>(out.size());
  AppendJobs(db, NonNumberOrderSql(f, broad, rest, std::max<std::int64_t>(0, f.offset - numbered)),
             out);
  return out;
}

std::optional<StoredResult> SelectStoredResult(Connection& db, const std::string& id,
                                               const Scope& scope) {
  // A reused sweep child links to the job that computed its result.
  Sql sql;
  sql.Add(std::string("SELECT ") + kStoredResultColumns +
              " FROM jobs j JOIN results r ON r.job_seq = COALESCE((SELECT o.seq FROM jobs o WHERE "
              "o.id = j.reused_from), j.seq) WHERE j.id = ?",
          id);
  AddScope(sql, scope, "j.project");
  auto s = db.Prepare(sql.text());
  sql.BindAll(s);
  if (!s.Step()) return std::nullopt;
  return StoredResultOf(s, 0);
}

std::map<std::string, std::int64_t> CountByStateIn(Connection& db, const Scope& scope) {
  std::map<std::string, std::int64_t> counts;  // every state, those with no job at 0
  for (JobState state : kJobStates) counts[std::string(StateName(state))] = 0;
  Sql sql;
  sql.Add("SELECT state, COUNT(*) FROM jobs WHERE 1");
  AddScope(sql, scope);
  sql.Add(" GROUP BY state");
  auto s = db.Prepare(sql.text());
  sql.BindAll(s);
  while (s.Step()) counts[s.Text(0)] = s.Int(1);
  return counts;
}

}  // namespace cablessail::jobs
