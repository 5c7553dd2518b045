// Tokens and the audit trail.
#include "jobs/store/tokens.hpp"

#include "jobs/store/sql_query.hpp"

namespace cablessail::jobs {
namespace {

constexpr const char* kTokenColumns = "id, hash, user, project, role, created_at, revoked_at";

TokenRecord ReadToken(const Statement& s) {
  return {s.Text(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5), s.OptText(6)};
}

}  // namespace

void AuditIn(Connection& db, const AuditEntry& e) {
  auto s = db.Prepare(
      "INSERT INTO audit (at, actor, project, action, target, detail) VALUES (?1, ?2, ?3, ?4, "
      "?5, ?6)");
  s.Bind(1, e.at.empty() ? Rfc3339Now() : e.at)
      .Bind(2, e.actor)
      .Bind(3, e.project)
      .Bind(4, e.action)
      .Bind(5, e.target)
      .Bind(6, e.detail)
      .Run();
}

std::vector<AuditEntry> ListAuditIn(Connection& db, const Scope& scope, int limit,
                                    std::optional<std::int64_t> before_seq) {
  Sql sql("SELECT seq, at, actor, project, action, target, detail FROM audit WHERE 1=1");
  AddScope(sql, scope);
  if (before_seq) sql.Add(" AND seq < ?", *before_seq);
  sql.Add(" ORDER BY seq DESC LIMIT ?", static_cast<std::int64_t>(limit));
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  std::vector<AuditEntry> out;
  while (s.Step()) {
    out.push_back({s.Int(0), s.Text(1), s.Text(2), s.Text(3), s.Text(4), s.Text(5), s.Text(6)});
  }
  return out;
}

void CreateTokenIn(Connection& db, const TokenRecord& t, const std::string& actor) {
  auto s = db.Prepare(
      "INSERT INTO tokens (id, hash, user, project, role, created_at) VALUES (?1, ?2, ?3, ?4, "
      "?5, ?6)");
  s.Bind(1, t.id).Bind(2, t.hash).Bind(3, t.user).Bind(4, t.project).Bind(5, t.role);
  s.Bind(6, t.created_at).Run();
  AuditIn(db, {0, "", actor, t.project, "token_create", t.id, t.user + " as " + t.role});
}

std::vector<TokenRecord> ListTokensIn(Connection& db, const Scope& scope) {
  Sql sql(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE 1=1");
  AddScope(sql, scope);
  sql.Add(" ORDER BY created_at, id");
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  std::vector<TokenRecord> out;
  while (s.Step()) out.push_back(ReadToken(s));
  return out;
}

bool RevokeTokenIn(Connection& db, const std::string& id, const Scope& scope,
                   const std::string& actor) {
  Sql sql;
  sql.Add("UPDATE tokens SET revoked_at = ?", Rfc3339Now());
  sql.Add(" WHERE id = ? AND revoked_at IS NULL", id);
  AddScope(sql, scope);
  sql.Add(" RETURNING project");
  auto s = db.PrepareOnce(sql.text());
  sql.BindAll(s);
  if (!s.Step()) return false;
  const std::string project = s.Text(0);
  s.Run();
  AuditIn(db, {0, "", actor, project, "token_revoke", id, ""});
  return true;
}

std::optional<TokenRecord> FindTokenIn(Connection& db, const std::string& hash) {
  auto s = db.Prepare(std::string("SELECT ") + kTokenColumns + " FROM tokens WHERE hash = ?1");
  s.Bind(1, hash);
  if (!s.Step()) return std::nullopt;
  return ReadToken(s);
}

}  // namespace cablessail::jobs
