// The enum <-> name tables (engine/common/named_enum.hpp) behind job states, roles and sweep modes:
// every value named once, each name parsed back, nothing else parsed.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "engine/common/named_enum.hpp"
#include "jobs/core/job_state.hpp"
#include "jobs/core/principal.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {
namespace {

template <typename Table>
void ExpectRoundTrip(const Table& table) {
  std::set<std::string> names;
  for (const auto& e : table.entries()) {
    EXPECT_EQ(table.Name(e.value), std::string(e.name));
    EXPECT_EQ(table.Parse(e.name), e.value) << e.name;
    EXPECT_TRUE(names.insert(e.name).second) << e.name << " twice";
  }
  EXPECT_FALSE(table.Parse("").has_value());
  EXPECT_FALSE(table.Parse("no such name").has_value());
}

TEST(NamedEnum, TablesRoundTrip) {
  ExpectRoundTrip(kJobStateNames);
  ExpectRoundTrip(kRoleNames);
  ExpectRoundTrip(kSweepModeNames);
  ExpectRoundTrip(kSamplingNames);
}

TEST(NamedEnum, NamesAreTheOnesTheApiAndDatabaseUse) {
  EXPECT_EQ(StateNames(), "queued, running, succeeded, failed, cancelled");
  EXPECT_EQ(kRoleNames.Names(), "reader, writer, admin");
  EXPECT_EQ(kSweepModeNames.Names("|"), "grid|zip|sample");
  EXPECT_EQ(std::string(RoleName(Role::kWriter)), "writer");
  EXPECT_EQ(RoleFromString("admin"), Role::kAdmin);
  EXPECT_FALSE(RoleFromString("Admin").has_value());  // exact names only, as before
  EXPECT_EQ(SweepModeName(SweepMode::kZip), "zip");
  EXPECT_EQ(ParseState("cancelled"), JobState::kCancelled);
}

TEST(NamedEnum, DenseCheckCatchesGapsAndDuplicates) {
  enum class E { kA, kB, kC };
  constexpr engine::NamedEnum<E, 2> gap({{{E::kA, "a"}, {E::kC, "c"}}});
  constexpr engine::NamedEnum<E, 2> twice({{{E::kA, "a"}, {E::kB, "a"}}});
  constexpr engine::NamedEnum<E, 3> whole({{{E::kA, "a"}, {E::kB, "b"}, {E::kC, "c"}}});
  static_assert(!gap.IsDense() && !twice.IsDense() && whole.IsDense());
  static_assert(whole.Parse("b") == E::kB && !whole.Parse("d"));
  EXPECT_STREQ(gap.Name(E::kB), "");  // not in the table
}

}  // namespace
}  // namespace cablessail::jobs
