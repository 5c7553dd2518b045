// Results over the inline limit live in files beside the database
// (jobs/store/result_artifacts.hpp): written before the commit that names them, read back checked,
// removed with their rows, and never left behind by a finish that did not commit.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <utime.h>

#include <filesystem>
#include <fstream>

#include "jobs/core/canonical.hpp"
#include "jobs/store/store.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail::jobs {
namespace {

namespace fs = std::filesystem;

NewJob MakeJob(const std::string& spec) {
  NewJob job;
  job.kind = "poly_fit";
  job.spec = spec;
  job.spec_hash = "hash" + spec;
  job.engine_version = "test";
  job.timeout_s = 60;
  job.request_hash = "r" + spec;
  return job;
}

// A result of about `bytes` bytes with one indexable number.
std::string BigResult(size_t bytes, int x) {
  return "{\"x\":" + std::to_string(x) + ",\"pad\":\"" + std::string(bytes, 'a') + "\"}";
}

std::vector<std::string> FilesIn(const std::string& folder) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec)) names.push_back(e.path().filename());
  return names;
}

std::string Sql1(const std::string& db, const std::string& query) {
  Connection c(db, true);
  auto s = c.Prepare(query);
  return s.Step() ? s.Text(0) : "";
}

class ArtifactTest : public ::testing::Test {
 protected:
  testing::TempDir dir;
  std::string path = dir.File("jobs.db");
  std::string folder = path + ".results";
  StoreOptions options{.result_inline_bytes = 1000};

  // Inserts, claims and completes a job with `result`; returns its id.
  std::string Finished(Store& store, const std::string& spec, const std::string& result) {
    const std::string id = store.Insert(MakeJob(spec)).job.id;
    EXPECT_EQ(store.ClaimNext("w", 60)->id, id);
    EXPECT_TRUE(store.Complete(id, "w", result));
    return id;
  }
};

TEST_F(ArtifactTest, ALargeResultIsAFileTheRowNamesAndASmallOneStaysInline) {
  Store store(path, options);
  const std::string big = BigResult(5000, 7);
  const std::string big_id = Finished(store, R"({"n":1})", big);
  const std::string small_id = Finished(store, R"({"n":2})", R"({"x":3})");

  const auto stored = store.GetStoredResult(big_id, Scope::All());
  ASSERT_TRUE(stored && stored->artifact);
  EXPECT_EQ(stored->artifact->sha256, Sha256Hex(big));
  EXPECT_EQ(stored->artifact->bytes, static_cast<std::int64_t>(big.size()));
  EXPECT_EQ(stored->artifact->file.rfind(big_id + ".", 0), 0u) << stored->artifact->file;
  EXPECT_EQ(*store.GetResult(big_id, Scope::All()), big) << "read back byte for byte";
  EXPECT_EQ(FilesIn(folder), std::vector<std::string>{stored->artifact->file});

  const auto inline_result = store.GetStoredResult(small_id, Scope::All());
  ASSERT_TRUE(inline_result);
  EXPECT_FALSE(inline_result->artifact);
  EXPECT_EQ(inline_result->text, R"({"x":3})");

  // Private like the database; the row keeps no copy; its numbers are still indexed.
  struct stat st {};
  ASSERT_EQ(stat(folder.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  ASSERT_EQ(stat(store.artifacts().PathOf(*stored->artifact).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(Sql1(path,
                 "SELECT r.result FROM results r JOIN jobs j ON j.seq = r.job_seq WHERE "
                 "j.id = '" +
                     big_id + "'"),
            "{}");
  EXPECT_EQ(Sql1(path,
                 "SELECT value FROM result_numbers n JOIN jobs j ON j.seq = n.job_seq "
                 "WHERE j.id = '" +
                     big_id + "' AND pointer = '/x'"),
            "7.0");
}

TEST_F(ArtifactTest, ADamagedOrMissingFileIsAnErrorNeverAnotherResult) {
  Store store(path, options);
  const std::string id = Finished(store, R"({"n":1})", BigResult(5000, 1));
  const auto ref = *store.GetStoredResult(id, Scope::All())->artifact;
  {
    std::fstream f(store.artifacts().PathOf(ref), std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('b');  // same size, other bytes
  }
  EXPECT_THROW(store.GetResult(id, Scope::All()), SqliteError);
  fs::remove(store.artifacts().PathOf(ref));
  EXPECT_THROW(store.GetResult(id, Scope::All()), SqliteError);
  // Nor is it offered for reuse: the child computes again.
  EXPECT_FALSE(store.FindReusable("hash{\"n\":1}", "test", "default"));
}

TEST_F(ArtifactTest, ReuseReadsTheArtifact) {
  Store store(path, options);
  const std::string big = BigResult(5000, 2);
  const std::string id = Finished(store, R"({"n":1})", big);
  const auto reusable = store.FindReusable("hash{\"n\":1}", "test", "default");
  ASSERT_TRUE(reusable);
  EXPECT_EQ(reusable->job_id, id);
  EXPECT_EQ(reusable->result, big);
}

TEST_F(ArtifactTest, AFinishThatLostItsLeaseLeavesNoFile) {
  Store store(path, options);
  const std::string id = store.Insert(MakeJob(R"({"n":1})")).job.id;
  ASSERT_TRUE(store.ClaimNext("w", 60));
  EXPECT_FALSE(store.Complete(id, "another-worker", BigResult(5000, 1)));
  EXPECT_TRUE(FilesIn(folder).empty()) << FilesIn(folder).front();
  EXPECT_TRUE(store.Complete(id, "w", BigResult(5000, 1)));
  EXPECT_EQ(FilesIn(folder).size(), 1u);
}

TEST_F(ArtifactTest, PurgeRemovesTheFilesOfThePurgedJobs) {
  Store store(path, options);
  const std::string id = Finished(store, R"({"n":1})", BigResult(5000, 1));
  ASSERT_EQ(FilesIn(folder).size(), 1u);
  PurgeOptions purge;
  purge.finished_before = "9999-01-01T00:00:00Z";
  purge.scope = Scope::All();
  purge.dry_run = true;
  EXPECT_EQ(store.Purge(purge).size(), 1u);
  EXPECT_EQ(FilesIn(folder).size(), 1u) << "a dry run removes nothing";
  purge.dry_run = false;
  EXPECT_EQ(store.Purge(purge), std::vector<std::string>{id});
  EXPECT_TRUE(FilesIn(folder).empty());
}

TEST_F(ArtifactTest, OpeningRemovesOldFilesNoRowNamesAndKeepsTheRest) {
  std::string kept;
  {
    Store store(path, options);
    const std::string id = Finished(store, R"({"n":1})", BigResult(5000, 1));
    kept = store.GetStoredResult(id, Scope::All())->artifact->file;
  }
  const auto touch = [&](const std::string& name, double age_s) {
    std::ofstream(folder + "/" + name) << "{}";
    const std::time_t when = std::time(nullptr) - static_cast<std::time_t>(age_s);
    const utimbuf times{when, when};
    utime((folder + "/" + name).c_str(), &times);
  };
  touch("jcrashed.0123456789abcdef.json", 3600);         // a finish that never committed
  touch("jcrashed.0123456789abcdef.json.tmp.42", 3600);  // a write cut short
  touch("jother.fedcba9876543210.json", 10);             // maybe another process's, committing
  touch("notes.txt", 3600);                              // not ours
  // And the store's own file, though old, stays: its row names it.
  const std::time_t old = std::time(nullptr) - 3600;
  const utimbuf times{old, old};
  utime((folder + "/" + kept).c_str(), &times);
  Store reopened(path, options);
  auto files = FilesIn(folder);
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{kept, "jother.fedcba9876543210.json", "notes.txt"}));
}

TEST_F(ArtifactTest, BackupCopiesTheArtifactsBesideTheCopy) {
  std::string id;
  {
    Store store(path, options);
    id = Finished(store, R"({"n":1})", BigResult(5000, 4));
    Finished(store, R"({"n":2})", R"({"x":1})");
  }
  const std::string copy = dir.File("copy.db");
  EXPECT_EQ(BackupDatabase(path, copy), 1);
  fs::remove_all(folder);  // the copy stands alone
  Store restored(copy, options);
  EXPECT_EQ(*restored.GetResult(id, Scope::All()), BigResult(5000, 4));
}

}  // namespace
}  // namespace cablessail::jobs
