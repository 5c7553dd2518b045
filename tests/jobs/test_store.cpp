#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "jobs/store/store.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail::jobs {
namespace {

NewJob MakeJob(const std::string& spec = R"({"n":1})", std::vector<std::string> tags = {}) {
  NewJob job;
  job.kind = "poly_fit";
  job.spec = spec;
  job.spec_hash = "h";
  job.engine_version = "test";
  job.tags = std::move(tags);
  job.timeout_s = 60;
  job.request_hash = "r" + spec;
  return job;
}

class StoreTest : public ::testing::Test {
 protected:
  testing::TempDir dir;
  std::string path = dir.File("jobs.db");
};

TEST_F(StoreTest, MigratesAndReopens) {
  std::string id;
  {
    Store store(path);
    EXPECT_EQ(store.schema_version(), Store::LatestSchemaVersion());
    EXPECT_GE(Store::LatestSchemaVersion(), 2);  // 1 jobs, 2 sweeps, 3 team
    id = store.Insert(MakeJob()).job.id;
  }
  Store again(path);
  EXPECT_EQ(again.schema_version(), Store::LatestSchemaVersion());
  const auto job = again.Get(id, Scope::All());
  ASSERT_TRUE(job);
  EXPECT_EQ(job->state, JobState::kQueued);
  EXPECT_EQ(job->attempt, 0);
  EXPECT_EQ(job->spec, R"({"n":1})");
}

TEST_F(StoreTest, CountByStateNamesEveryStateTheTableAccepts) {
  Store store(path);
  store.Insert(MakeJob());
  const auto counts = store.CountByState();
  ASSERT_EQ(counts.size(), kJobStates.size());
  for (JobState state : kJobStates) {
    const auto it = counts.find(std::string(StateName(state)));
    ASSERT_NE(it, counts.end()) << state;
    EXPECT_EQ(it->second, state == JobState::kQueued ? 1 : 0) << state;
  }
  // The table's CHECK constraint takes exactly these names.
  Connection db(path, false);
  for (JobState state : kJobStates)
    db.Exec("UPDATE jobs SET state = '" + std::string(StateName(state)) + "'");
  EXPECT_THROW(db.Exec("UPDATE jobs SET state = 'paused'"), SqliteError);
}

TEST_F(StoreTest, RefusesANewerSchema) {
  { Store store(path); }
  {
    Connection db(path, false);
    db.Exec("PRAGMA user_version=99");
  }
  EXPECT_THROW(Store store(path), SqliteError);
}

TEST_F(StoreTest, ClaimRunsOldestFirstAndCompletesOnce) {
  Store store(path);
  const auto a = store.Insert(MakeJob(R"({"n":1})")).job;
  const auto b = store.Insert(MakeJob(R"({"n":2})")).job;
  const auto claimed = store.ClaimNext("w1", 10);
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, a.id);
  EXPECT_EQ(claimed->state, JobState::kRunning);
  EXPECT_EQ(claimed->attempt, 1);
  EXPECT_GT(claimed->version, a.version);
  EXPECT_FALSE(store.Complete(a.id, "someone-else", "{}")) << "a worker without the lease";
  EXPECT_TRUE(store.Complete(a.id, "w1", R"({"ok":true})"));
  EXPECT_FALSE(store.Complete(a.id, "w1", R"({"ok":2})")) << "finished jobs are final";
  EXPECT_EQ(*store.GetResult(a.id, Scope::All()), R"({"ok":true})");
  EXPECT_EQ(store.Get(a.id, Scope::All())->state, JobState::kSucceeded);
  EXPECT_EQ(store.Get(a.id, Scope::All())->progress, 1.0);
  EXPECT_EQ(store.ClaimNext("w1", 10)->id, b.id);
  EXPECT_FALSE(store.ClaimNext("w1", 10)) << "queue empty";
}

TEST_F(StoreTest, SubmissionsAreFsyncedAndWorkersWritesAreNot) {
  std::string id;
  {
    Store store(path);
    const auto before = store.Stats();
    id = store.Insert(MakeJob()).job.id;
    const auto inserted = store.Stats();
    EXPECT_EQ(inserted.full_commits, before.full_commits + 1) << "a 202 waits for the fsync";
    EXPECT_EQ(inserted.normal_commits, before.normal_commits);
    ASSERT_TRUE(store.ClaimNext("w1", 10));
    store.Heartbeat("w1", {{id, 0.5}}, 10);
    EXPECT_TRUE(store.Complete(id, "w1", R"({"ok":true})"));
    const auto worked = store.Stats();
    EXPECT_EQ(worked.full_commits, inserted.full_commits);
    EXPECT_EQ(worked.normal_commits, inserted.normal_commits + 3) << "claim, heartbeat, finish";
    // A cancel is the user's word: durable again.
    const auto other = store.Insert(MakeJob(R"({"n":2})")).job;
    store.RequestCancel(other.id, Scope::All(), std::nullopt, "me");
    EXPECT_EQ(store.Stats().full_commits, worked.full_commits + 2);
  }
  // NORMAL commits survive the process (WAL): only a power loss could undo them.
  Store again(path);
  EXPECT_EQ(again.Get(id, Scope::All())->state, JobState::kSucceeded);
}

TEST_F(StoreTest, ExpiredLeasesRequeueThenFailAsWorkerLost) {
  Store store(path);
  const auto job = store.Insert(MakeJob()).job;
  ASSERT_TRUE(store.ClaimNext("dead", -1.0));  // a lease already expired
  auto [requeued, failed] = store.RecoverExpired(2);
  EXPECT_EQ(requeued, 1);
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(store.Get(job.id, Scope::All())->state, JobState::kQueued);
  ASSERT_TRUE(store.ClaimNext("dead-again", -1.0));
  EXPECT_EQ(store.Get(job.id, Scope::All())->attempt, 2);
  std::tie(requeued, failed) = store.RecoverExpired(2);
  EXPECT_EQ(failed, 1);
  const auto lost = store.Get(job.id, Scope::All());
  EXPECT_EQ(lost->state, JobState::kFailed);
  ASSERT_TRUE(lost->error);
  EXPECT_NE(lost->error->find("worker_lost"), std::string::npos);
  // A live lease is left alone.
  const auto live = store.Insert(MakeJob(R"({"n":3})")).job;
  ASSERT_TRUE(store.ClaimNext("alive", 60));
  EXPECT_EQ(store.RecoverExpired(2).first, 0);
  EXPECT_EQ(store.Get(live.id, Scope::All())->state, JobState::kRunning);
}

TEST_F(StoreTest, HeartbeatStoresLiveProgressOfEachJobAndBumpsTheVersion) {
  Store store(path);
  const auto a = store.Insert(MakeJob(R"({"n":1})")).job;
  const auto b = store.Insert(MakeJob(R"({"n":2})")).job;
  store.ClaimNext("w", 60);
  store.ClaimNext("w", 60);
  const auto before = store.Get(a.id, Scope::All())->version;
  store.Heartbeat("w", {{a.id, 0.1}, {b.id, 0.2}}, 60, {{a.id, R"({"phase":"training"})"}});
  EXPECT_EQ(store.Get(a.id, Scope::All())->live, R"({"phase":"training"})");
  EXPECT_FALSE(store.Get(b.id, Scope::All())->live) << "one job's live text never lands on another";
  EXPECT_GT(store.Get(a.id, Scope::All())->version, before);
  const auto same = store.Get(a.id, Scope::All())->version;
  store.Heartbeat("w", {{a.id, 0.1}}, 60);  // nothing new: live kept, version unchanged
  EXPECT_EQ(store.Get(a.id, Scope::All())->live, R"({"phase":"training"})");
  EXPECT_EQ(store.Get(a.id, Scope::All())->version, same);
}

TEST_F(StoreTest, HeartbeatRenewsLeaseAndReportsCancel) {
  Store store(path);
  const auto job = store.Insert(MakeJob()).job;
  store.ClaimNext("w", 0.2);
  EXPECT_TRUE(store.Heartbeat("w", {{job.id, 0.5}}, 60).empty());
  EXPECT_EQ(store.Get(job.id, Scope::All())->progress, 0.5);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(store.RecoverExpired(3).first, 0) << "the heartbeat extended the lease";
  EXPECT_EQ(store.RequestCancel(job.id, Scope::All(), std::nullopt, "test"),
            CancelOutcome::kRequested);
  EXPECT_EQ(store.Heartbeat("w", {{job.id, 0.6}}, 60), std::vector<std::string>{job.id});
  EXPECT_TRUE(store.FinishCancelled(job.id, "w"));
  EXPECT_EQ(store.RequestCancel(job.id, Scope::All(), std::nullopt, "test"),
            CancelOutcome::kFinished);
  EXPECT_EQ(store.RequestCancel("nope", Scope::All(), std::nullopt, "test"),
            CancelOutcome::kNotFound);
  const auto queued = store.Insert(MakeJob(R"({"n":9})")).job;
  EXPECT_EQ(store.RequestCancel(queued.id, Scope::All(), std::nullopt, "test"),
            CancelOutcome::kCancelled);
  EXPECT_EQ(store.Get(queued.id, Scope::All())->state, JobState::kCancelled);
  EXPECT_FALSE(store.ClaimNext("w", 10)) << "a cancelled job is never claimed";
}

// A heartbeat's check-only jobs (claimed ahead, their lease not due) are read for cancellation but
// not written: lease, progress and version stay; another worker's job is neither.
TEST_F(StoreTest, HeartbeatChecksCancelOfCheckOnlyJobsWithoutWritingThem) {
  Store store(path);
  const auto a = store.Insert(MakeJob(R"({"n":1})")).job;
  const auto b = store.Insert(MakeJob(R"({"n":2})")).job;
  const auto other = store.Insert(MakeJob(R"({"n":3})")).job;
  ASSERT_TRUE(store.ClaimNext("w", 60));
  ASSERT_TRUE(store.ClaimNext("w", 60));
  ASSERT_TRUE(store.ClaimNext("v", 60));
  const auto before = *store.Get(b.id, Scope::All());
  EXPECT_EQ(store.RequestCancel(b.id, Scope::All(), std::nullopt, "test"),
            CancelOutcome::kRequested);
  EXPECT_EQ(store.RequestCancel(other.id, Scope::All(), std::nullopt, "test"),
            CancelOutcome::kRequested);
  const auto requested = *store.Get(b.id, Scope::All());
  const auto cancel =
      store.Heartbeat("w", {{a.id, 0.5}, {b.id, 0.7}, {other.id, 0.1}}, 600, {}, {b.id, other.id});
  EXPECT_EQ(cancel, std::vector<std::string>{b.id}) << "another owner's job is not reported";
  const auto after = *store.Get(b.id, Scope::All());
  EXPECT_EQ(after.lease_expires_at, before.lease_expires_at);
  EXPECT_EQ(after.progress, 0.0);
  EXPECT_EQ(after.version, requested.version);
  const auto renewed = *store.Get(a.id, Scope::All());
  EXPECT_EQ(renewed.progress, 0.5);
  EXPECT_GT(renewed.lease_expires_at, before.lease_expires_at + 500);
  EXPECT_EQ(store.Get(other.id, Scope::All())->progress, 0.0);
}

TEST_F(StoreTest, IdempotencyKeyReplaysOrConflicts) {
  Store store(path);
  auto job = MakeJob();
  job.idempotency_key = "k1";
  const auto first = store.Insert(job);
  EXPECT_EQ(first.status, InsertOutcome::Status::kCreated);
  const auto replay = store.Insert(job);
  EXPECT_EQ(replay.status, InsertOutcome::Status::kExisting);
  EXPECT_EQ(replay.job.id, first.job.id);
  job.request_hash = "different";
  EXPECT_EQ(store.Insert(job).status, InsertOutcome::Status::kKeyConflict);
  EXPECT_EQ(store.CountByState()["queued"], 1);
}

TEST_F(StoreTest, ListsNewestFirstWithFiltersAndCursor) {
  Store store(path);
  std::vector<std::string> ids;
  for (int i = 0; i < 25; ++i) {
    ids.push_back(
        store.Insert(MakeJob("{\"n\":" + std::to_string(i) + "}", {i % 2 ? "odd" : "even"}))
            .job.id);
  }
  ListFilter filter;
  filter.limit = 10;
  auto page = store.List(filter);
  ASSERT_EQ(page.size(), 10u);
  EXPECT_EQ(page[0].id, ids[24]);
  filter.before_seq = page.back().seq;
  page = store.List(filter);
  EXPECT_EQ(page[0].id, ids[14]);
  filter = {};
  filter.tags = {"odd"};
  filter.limit = 100;
  EXPECT_EQ(store.List(filter).size(), 12u);
  filter.state = JobState::kRunning;
  EXPECT_TRUE(store.List(filter).empty());
}

// A numeric result filter matching more jobs than fit a set is checked job by job while scanning
// newest first; matching few, it is a set. Both must give the same pages as the definition.
TEST_F(StoreTest, ResultNumberFiltersGiveTheSamePagesNarrowAndBroad) {
  Store store(path, {.synchronous = "normal"});
  const int n = 2600;  // more matches than the set strategy takes (2000)
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) {
    ids.push_back(store.Insert(MakeJob("{\"n\":" + std::to_string(i) + "}")).job.id);
    ASSERT_TRUE(store.ClaimNext("w", 60));
    ASSERT_TRUE(store.Complete(ids.back(), "w", "{\"x\":" + std::to_string(i) + "}"));
  }
  const auto where = [](const std::string& op, double v) {
    FieldFilter f;
    f.on_result = true;
    f.path = "$.x";
    f.index_pointer = "/x";
    f.op = op;
    f.value = v;
    return f;
  };
  const auto page_ids = [&](const ListFilter& f) {
    std::vector<std::string> out;
    for (const auto& job : store.List(f)) out.push_back(job.id);
    return out;
  };
  ListFilter broad;
  broad.where = {where(">=", 100)};  // 2500 matches
  broad.limit = 5;
  EXPECT_EQ(page_ids(broad),
            (std::vector<std::string>{ids[2599], ids[2598], ids[2597], ids[2596], ids[2595]}));
  broad.where = {where("<", 2500)};  // 2500 matches, none of them the newest 100
  broad.before_seq = store.Get(ids[2550], Scope::All())->seq;
  EXPECT_EQ(page_ids(broad),
            (std::vector<std::string>{ids[2499], ids[2498], ids[2497], ids[2496], ids[2495]}));
  ListFilter narrow;
  narrow.where = {where("<", 3), where("!=", 1)};  // a set, then a broad check
  narrow.limit = 50;
  EXPECT_EQ(page_ids(narrow), (std::vector<std::string>{ids[2], ids[0]}));
  narrow.where = {where(">", 1e9)};
  EXPECT_TRUE(page_ids(narrow).empty());
}

// order_by an indexed result number walks the index: numbers in value order (ties newest or
// oldest first with the direction), then a non-number there, then no value; paged by offset the
// pages join up to the whole list; a filter applies to both parts. The unindexed path (the same
// filter without index_pointer) is the reference for the numbers and for the jobs without one.
TEST_F(StoreTest, OrderByAnIndexedResultNumberWalksTheIndexAndPagesAcrossItsEnd) {
  Store store(path, {.synchronous = "normal"});
  const std::vector<std::string> results = {R"({"x":3})", R"({"x":1})",   R"({"x":"text"})",
                                            R"({"y":5})", R"({"x":2})",   R"({"x":true})",
                                            R"({"x":1})", R"({"x":null})"};
  std::vector<std::string> ids;
  for (size_t i = 0; i < results.size(); ++i) {
    ids.push_back(store.Insert(MakeJob("{\"n\":" + std::to_string(i) + "}")).job.id);
    ASSERT_TRUE(store.ClaimNext("w", 60));
    ASSERT_TRUE(store.Complete(ids.back(), "w", results[i]));
  }
  ids.push_back(store.Insert(MakeJob(R"({"n":99})")).job.id);  // queued: no result at all
  const auto page_ids = [&](ListFilter f) {
    std::vector<std::string> out;
    for (const auto& job : store.List(f)) out.push_back(job.id);
    return out;
  };
  ListFilter f;
  f.order_result_path = "$.x";
  f.order_index_pointer = "/x";
  f.limit = 100;
  f.descending = false;
  using V = std::vector<std::string>;
  // true is 1 in the index, as json_extract gives it; equal values by seq in the direction.
  const V ascending = {ids[1], ids[5], ids[6], ids[4], ids[0], ids[2], ids[3], ids[7], ids[8]};
  EXPECT_EQ(page_ids(f), ascending);
  f.descending = true;
  const V descending = {ids[0], ids[4], ids[6], ids[5], ids[1], ids[2], ids[8], ids[7], ids[3]};
  EXPECT_EQ(page_ids(f), descending);
  // Ascending, the unindexed path gives the same order (numbers, then the string, then nulls).
  ListFilter reference = f;
  reference.descending = false;
  reference.order_index_pointer.clear();
  EXPECT_EQ(page_ids(reference), ascending);
  // Pages of 2 by offset, across the end of the numbers: the same list.
  for (const bool desc : {false, true}) {
    f.descending = desc;
    V joined;
    for (std::int64_t offset = 0; offset < 12; offset += 2) {
      f.limit = 2;
      f.offset = offset;
      const auto page = page_ids(f);
      joined.insert(joined.end(), page.begin(), page.end());
    }
    EXPECT_EQ(joined, desc ? descending : ascending);
  }
  // A filter holds on both parts: only even n (spec) among them.
  FieldFilter even;
  even.on_result = false;
  even.path = "$.n";
  even.op = "<";
  even.value = 4.0;
  f.where = {even};
  f.limit = 100;
  f.offset = 0;
  f.descending = false;
  EXPECT_EQ(page_ids(f), (V{ids[1], ids[0], ids[2], ids[3]}));
}

// A finish writes the job's final live report in the same update that ends it, and nothing at all
// (neither state nor live report) for a worker that lost the lease.
TEST_F(StoreTest, FinishStoresTheFinalLiveReportOnlyWithTheLease) {
  Store store(path);
  const auto job = store.Insert(MakeJob()).job;
  ASSERT_TRUE(store.ClaimNext("w1", 60));
  store.Heartbeat("w1", {{job.id, 0.5}}, 60, {{job.id, R"({"phase":"training"})"}});
  const auto before = *store.Get(job.id, Scope::All());
  Store::Finish lost;
  lost.id = job.id;
  lost.state = JobState::kSucceeded;
  lost.result = R"({"x":1})";
  lost.live = R"({"phase":"done"})";
  Store::Finish mine = lost;
  EXPECT_FALSE(store.FinishAndClaim(&lost, "w2", 60, false).finished);
  const auto unchanged = *store.Get(job.id, Scope::All());
  EXPECT_EQ(unchanged.state, JobState::kRunning);
  EXPECT_EQ(unchanged.live, R"({"phase":"training"})");
  EXPECT_EQ(unchanged.version, before.version);
  EXPECT_TRUE(store.FinishAndClaim(&mine, "w1", 60, false).finished);
  const auto done = *store.Get(job.id, Scope::All());
  EXPECT_EQ(done.state, JobState::kSucceeded);
  EXPECT_EQ(done.live, R"({"phase":"done"})");
  EXPECT_EQ(done.version, before.version + 1);
  EXPECT_EQ(*store.GetResult(job.id, Scope::All()), R"({"x":1})");
}

// Past half the frame threshold a commit wakes the background checkpointer at once (its tick
// here is an hour), so the writer, copying only at the full threshold, finds little left to copy.
TEST_F(StoreTest, CommitsPastHalfTheFrameThresholdWakeTheCheckpointer) {
  StoreOptions options;
  options.checkpoint_interval_s = 3600;
  options.idle_checkpoint_s = 3600;
  options.checkpoint_frames = 400;
  Store store(path, options);
  const std::int64_t frame_bytes = 4096 + 24;
  const std::string padding(3000, 'x');
  for (int i = 0; i < 200 && store.Stats().wal_bytes < 240 * frame_bytes; ++i) {
    store.Insert(MakeJob("{\"n\":" + std::to_string(i) + ",\"pad\":\"" + padding + "\"}"));
  }
  // Short of the writer's own threshold: only the checkpointer can have copied frames.
  ASSERT_LT(store.Stats().wal_bytes, 400 * frame_bytes);
  for (int i = 0; i < 1000 && store.Stats().passive_checkpoints == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_GE(store.Stats().passive_checkpoints, 1u);
}

TEST_F(StoreTest, ConcurrentWritersLoseNothing) {
  Store store(path, {.synchronous = "normal"});
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::set<std::string> ids;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 100; ++i) {
        const auto id = store
                            .Insert(MakeJob("{\"t\":" + std::to_string(t) +
                                            ",\"i\":" + std::to_string(i) + "}"))
                            .job.id;
        std::lock_guard lock(mutex);
        ids.insert(id);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(ids.size(), 800u);
  EXPECT_EQ(store.CountByState()["queued"], 800);
}

// One table of names: the API, the database and the CLI all spell states through it.
TEST(JobState, NamesRoundTripAndJsonWritesTheName) {
  for (JobState s : kJobStates) {
    EXPECT_EQ(ParseState(StateName(s)), s);
    EXPECT_EQ(nlohmann::json(s), std::string(StateName(s)));
  }
  EXPECT_EQ(ParseState("done"), std::nullopt);
  EXPECT_EQ(ParseState("Succeeded"), std::nullopt);
  EXPECT_EQ(StateNames(), "queued, running, succeeded, failed, cancelled");
  EXPECT_TRUE(IsLive(JobState::kQueued) && IsLive(JobState::kRunning));
  EXPECT_FALSE(IsLive(JobState::kSucceeded) || IsLive(JobState::kFailed) ||
               IsLive(JobState::kCancelled));
}

TEST(Ids, AreUniqueAndSortByTime) {
  std::set<std::string> seen;
  std::string previous;
  for (int i = 0; i < 1000; ++i) {
    const auto id = NewJobId();
    EXPECT_EQ(id.size(), 27u);
    EXPECT_TRUE(seen.insert(id).second);
    EXPECT_GE(id.substr(0, 11), previous.substr(0, std::min<size_t>(11, previous.size())));
    previous = id;
  }
  EXPECT_EQ(Rfc3339Now().size(), 24u);
}

}  // namespace
}  // namespace cablessail::jobs
