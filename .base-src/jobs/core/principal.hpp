// Who is asking (a Principal, with its Role) and what a query may touch (a Scope). Plain values
// shared by the store, which scopes every read and write, and by auth/, which makes them from
// tokens; they sit in core/ so the store needs nothing from auth/.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "engine/common/named_enum.hpp"

namespace cablessail::jobs {

enum class Role { kReader = 1, kWriter = 2, kAdmin = 3 };
// As tokens store them (the CHECK of the tokens table) and `--role` takes them.
inline constexpr engine::NamedEnum<Role, 3> kRoleNames({{
    {Role::kReader, "reader"},
    {Role::kWriter, "writer"},
    {Role::kAdmin, "admin"},
}});
static_assert(kRoleNames.IsDense(1), "every Role named, in declaration order");
std::optional<Role> RoleFromString(std::string_view name);
const char* RoleName(Role role);

// The projects a query may touch. Every store read and write that names a job takes one, and the
// store adds the predicate to the SQL itself (see AddScope in jobs/store/sql_query.hpp).
struct Scope {
  std::optional<std::string> project;  // nullopt: every project (auth off, or admin tools)
  static Scope All() { return {}; }
  static Scope Project(std::string p) { return {std::move(p)}; }
};

// Who makes a request. With --auth off every request is Local(): admin over every project, and
// what it submits goes to project "default".
struct Principal {
  std::string user;
  std::optional<std::string> project;  // nullopt: every project
  Role role = Role::kReader;
  std::string token_id;  // empty without a token

  static Principal Local();
  Scope scope() const { return {project}; }
  std::string home_project() const { return project.value_or("default"); }
  bool Has(Role at_least) const { return static_cast<int>(role) >= static_cast<int>(at_least); }
  // Writers act on what they created; admins on everything in their scope.
  std::optional<std::string> owner_restriction() const {
    return Has(Role::kAdmin) ? std::nullopt : std::optional<std::string>(user);
  }
};

// An API token as the store keeps it (the hash, never the secret); auth/ makes and checks them.
struct TokenRecord {
  std::string id, hash, user, project, role, created_at;
  std::optional<std::string> revoked_at;
};

// Names of users and projects: 1–64 of [A-Za-z0-9_.-].
bool IsValidName(std::string_view name);

}  // namespace cablessail::jobs
