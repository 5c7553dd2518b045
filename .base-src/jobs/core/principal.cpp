#include "jobs/core/principal.hpp"

#include <algorithm>
#include <cctype>

namespace cablessail::jobs {

std::optional<Role> RoleFromString(std::string_view name) { return kRoleNames.Parse(name); }

const char* RoleName(Role role) { return kRoleNames.Name(role); }

Principal Principal::Local() { return {"local", std::nullopt, Role::kAdmin, ""}; }

bool IsValidName(std::string_view name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

}  // namespace cablessail::jobs
