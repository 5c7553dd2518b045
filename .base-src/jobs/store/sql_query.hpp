// A parameterised SQL builder: fragments with `?` placeholders and their values side by side, so
// dynamic filters never splice user text into SQL. AddScope adds the project predicate every
// query over project-owned rows (jobs, sweeps, audit) must carry.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "jobs/core/principal.hpp"
#include "jobs/store/sqlite.hpp"

namespace cablessail::jobs {

class Sql {
 public:
  using Value = std::variant<std::int64_t, double, std::string>;
  explicit Sql(std::string text = {}) : text_(std::move(text)) {}

  Sql& Add(std::string_view fragment) {
    text_ += fragment;
    return *this;
  }
  // `fragment` holds exactly one `?`.
  Sql& Add(std::string_view fragment, Value value) {
    text_ += fragment;
    values_.push_back(std::move(value));
    return *this;
  }
  const std::string& text() const { return text_; }
  void BindAll(Statement& s) const {
    for (size_t i = 0; i < values_.size(); ++i) {
      std::visit([&](const auto& v) { s.Bind(static_cast<int>(i + 1), v); }, values_[i]);
    }
  }

 private:
  std::string text_;
  std::vector<Value> values_;
};

// " AND <column> = ?" when the scope is one project; nothing when it spans every project.
inline Sql& AddScope(Sql& sql, const Scope& scope, std::string_view column = "project") {
  if (scope.project) sql.Add(" AND ").Add(column).Add(" = ?", *scope.project);
  return sql;
}

}  // namespace cablessail::jobs
