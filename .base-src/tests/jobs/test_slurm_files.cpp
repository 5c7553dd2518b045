// The Slurm executor's pieces that need no Slurm: result files (atomic, checksummed, a cut-short
// file rejected), task files, run-chunk, the routing rule and the argv process runner.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "jobs/core/canonical.hpp"
#include "jobs/core/request.hpp"
#include "jobs/queue/executor.hpp"
#include "jobs/slurm/slurm_files.hpp"
#include "jobs/slurm/slurm_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail::jobs {
namespace {

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(SlurmResultFile, RoundTripsAndRejectsEveryCutAndFlippedByte) {
  testing::TempDir dir;
  const std::string path = dir.File("j1.res");
  const ChildResult written{JobState::kSucceeded, R"({"a":1.5,"summary":"ok"})"};
  WriteResultFile(path, written);
  const auto back = ReadResultFile(path);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->state, JobState::kSucceeded);
  EXPECT_EQ(back->payload, written.payload);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp." + std::to_string(getpid())));
  const std::string bytes = ReadAll(path);
  for (size_t cut = 0; cut < bytes.size(); ++cut) {  // every truncation is detected
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, cut);
    std::string why;
    EXPECT_FALSE(ReadResultFile(path, &why)) << "cut at " << cut;
    EXPECT_FALSE(why.empty());
  }
  std::string flipped = bytes;
  flipped[flipped.size() - 3] ^= 0x01;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << flipped;
  std::string why;
  EXPECT_FALSE(ReadResultFile(path, &why));
  EXPECT_EQ(why, "checksum mismatch");
  EXPECT_FALSE(ReadResultFile(dir.File("absent.res"), &why));
}

TEST(SlurmRunChunk, RunsEachChildOnceAndKeepsFinishedOnes) {
  testing::TempDir dir;
  auto request = ParseJobRequest(
      json::parse(R"({"kind":"poly_fit","spec":{"x":[0,1,2,3],"y":{"a":[1,3,5,7]},"orders":[1]}})"),
      BuiltinKinds());
  ASSERT_TRUE(std::holds_alternative<JobRequest>(request));
  WriteTaskFile(dir.File(TaskFileName(0)),
                {{"j1", "poly_fit", CanonicalJson(std::get<JobRequest>(request).spec), 1},
                 {"j2", "no_such_kind", "{}", 1}});
  EXPECT_EQ(RunChunk(dir.File(""), 0, BuiltinKinds()), 0);
  const auto j1 = ReadResultFile(dir.File("results/j1.res"));
  const auto j2 = ReadResultFile(dir.File("results/j2.res"));
  ASSERT_TRUE(j1 && j2);
  EXPECT_EQ(j1->state, JobState::kSucceeded) << j1->payload;
  EXPECT_EQ(j2->state, JobState::kFailed);
  EXPECT_NE(j2->payload.find("no_such_kind"), std::string::npos);
  // A requeued task does not redo a child whose result file is whole.
  const auto before = std::filesystem::last_write_time(dir.File("results/j1.res"));
  EXPECT_EQ(RunChunk(dir.File(""), 0, BuiltinKinds()), 0);
  EXPECT_EQ(std::filesystem::last_write_time(dir.File("results/j1.res")), before);
}

TEST(ExecutorRouting, RuleAndPerRequestChoice) {
  ExecutorRouting none;
  ExecutorRouting slurm;
  slurm.slurm_configured = true;
  slurm.min_sweep_points = 100;
  const json plain = json::object();
  EXPECT_EQ(std::get<std::string>(ChooseExecutor(plain, "nn_fk", 0, none)), "local");
  EXPECT_EQ(std::get<std::string>(ChooseExecutor(plain, "nn_fk", 0, slurm)), "slurm");
  EXPECT_EQ(std::get<std::string>(ChooseExecutor(plain, "mission_check", 99, slurm)), "local");
  EXPECT_EQ(std::get<std::string>(ChooseExecutor(plain, "mission_check", 100, slurm)), "slurm");
  EXPECT_EQ(std::get<std::string>(ChooseExecutor({{"executor", "local"}}, "nn_fk", 0, slurm)),
            "local");
  const auto refused = ChooseExecutor({{"executor", "slurm"}}, "poly_fit", 0, none);
  ASSERT_TRUE(std::holds_alternative<Problem>(refused));
  EXPECT_EQ(StoredStatus(std::get<Problem>(refused).code), 422);
  EXPECT_EQ(std::get<Problem>(refused).errors.at(0).path, "/executor");
  const auto bad = ChooseExecutor({{"executor", 3}}, "poly_fit", 0, slurm);
  ASSERT_TRUE(std::holds_alternative<Problem>(bad));
  EXPECT_EQ(std::get<Problem>(bad).errors.at(0).path, "/executor");
  json scratch;
  const json body = {{"kind", "poly_fit"}, {"executor", "local"}};
  EXPECT_FALSE(WithoutExecutor(body, scratch).contains("executor"));
  EXPECT_EQ(&WithoutExecutor(plain, scratch), &plain);
}

TEST(SlurmProcess, ArgvIsNotShellAndTimeoutsKill) {
  const auto echo = RunProcess({"echo", "$(touch /tmp/cablessail-injected); a b"}, 5);
  EXPECT_TRUE(echo.ok());
  EXPECT_EQ(echo.out, "$(touch /tmp/cablessail-injected); a b\n");
  EXPECT_FALSE(std::filesystem::exists("/tmp/cablessail-injected"));
  const auto start = std::chrono::steady_clock::now();
  const auto slow = RunProcess({"sleep", "30"}, 0.3);
  EXPECT_TRUE(slow.timed_out);
  EXPECT_FALSE(slow.ok());
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  const auto fails = RunProcess({"sh", "-c", "echo oops >&2; exit 3"}, 5);
  EXPECT_EQ(fails.exit_code, 3);
  EXPECT_EQ(fails.err, "oops\n");
  EXPECT_EQ(RunProcess({"/no/such/binary"}, 5).exit_code, 127);
}

}  // namespace
}  // namespace cablessail::jobs
