// Internal to jobs/store/: API tokens (hashes only) and the audit trail every state-changing
// write appends to.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "jobs/store/sqlite.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

// Appends `e` (at: now when empty).
void AuditIn(Connection& db, const AuditEntry& e);
std::vector<AuditEntry> ListAuditIn(Connection& db, const Scope& scope, int limit,
                                    std::optional<std::int64_t> before_seq);

void CreateTokenIn(Connection& db, const TokenRecord& t, const std::string& actor);
std::vector<TokenRecord> ListTokensIn(Connection& db, const Scope& scope);
// False for an unknown or already revoked id.
bool RevokeTokenIn(Connection& db, const std::string& id, const Scope& scope,
                   const std::string& actor);
std::optional<TokenRecord> FindTokenIn(Connection& db, const std::string& hash);

}  // namespace cablessail::jobs
