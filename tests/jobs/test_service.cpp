// The worker pool against a real SQLite file, with a test kind whose run time we control.
#include <gtest/gtest.h>

#include <thread>

#include "jobs/queue/service.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail::jobs {
namespace {

using namespace std::chrono_literals;

// Sleeps `steps` × `step_ms`, reporting progress each step, like a long sweep would.
class SlowKind final : public JobKind {
 public:
  SlowKind(std::string name, double timeout_s)
      : JobKind(std::move(name), "test kind", timeout_s, json::parse(R"({
          "type": "object", "additionalProperties": false, "required": ["steps"],
          "properties": {"steps": {"type": "integer", "minimum": 1},
                         "step_ms": {"type": "number", "minimum": 0, "default": 10}}})"),
                json::parse(R"({"type": "object"})")) {}

 protected:
  void DoNormalize(json&, engine::FieldErrors&) const override {}
  json DoRun(const json& spec, const RunContext& context) const override {
    const int steps = spec["steps"];
    for (int i = 0; i < steps; ++i) {
      std::this_thread::sleep_for(
          std::chrono::duration<double, std::milli>(spec["step_ms"].get<double>()));
      if (!context.progress((i + 1.0) / steps)) throw engine::Cancelled{};
    }
    return {{"steps", steps}, {"summary", "slept"}};
  }
};

// Reports phase "step" with its number at each of `steps` steps, then finishes (or waits to be
// cancelled after the last when `hold` is set): a kind whose phases change faster than a heartbeat.
class PhasedKind final : public JobKind {
 public:
  PhasedKind()
      : JobKind("phased", "test kind", 60.0, json::parse(R"({
          "type": "object", "additionalProperties": false, "required": ["steps"],
          "properties": {"steps": {"type": "integer", "minimum": 1},
                         "hold": {"type": "boolean", "default": false}}})"),
                json::parse(R"({"type": "object"})")) {}

 protected:
  void DoNormalize(json&, engine::FieldErrors&) const override {}
  json DoRun(const json& spec, const RunContext& context) const override {
    const int steps = spec["steps"];
    for (int i = 1; i <= steps; ++i) {
      context.report("step", {{"step", i}});
      if (!context.progress(static_cast<double>(i) / steps)) throw engine::Cancelled{};
    }
    while (spec["hold"].get<bool>()) {
      std::this_thread::sleep_for(5ms);
      if (!context.progress(1.0)) throw engine::Cancelled{};
    }
    return {{"steps", steps}, {"summary", "stepped"}};
  }
};

class ServiceTest : public ::testing::Test {
 protected:
  ServiceTest() {
    kinds.Add(std::make_unique<SlowKind>("slow", 60.0));
    kinds.Add(std::make_unique<SlowKind>("slow_with_short_timeout", 0.5));
    kinds.Add(std::make_unique<PhasedKind>());
  }

  std::unique_ptr<JobService> MakeService(int workers = 2, double lease_s = 10,
                                          double heartbeat_s = 0.05) {
    ServiceOptions options;
    options.workers = workers;
    options.lease_s = lease_s;
    options.heartbeat_s = heartbeat_s;
    options.owner = "test-" + std::to_string(++services_made);
    return std::make_unique<JobService>(*store, kinds, options);
  }

  std::string Submit(JobService& service, int steps, double step_ms = 10,
                     const std::string& kind = "slow") {
    auto out = service.Submit({{"kind", kind}, {"spec", {{"steps", steps}, {"step_ms", step_ms}}}},
                              std::nullopt, Principal::Local());
    return std::get<SubmitResult>(out).job.id;
  }

  JobRecord WaitFor(JobService& service, const std::string& id, JobState state,
                    std::chrono::milliseconds limit = 5000ms) {
    const auto until = std::chrono::steady_clock::now() + limit;
    for (;;) {
      auto job = service.Get(id, Principal::Local());
      if (job->state == state || std::chrono::steady_clock::now() > until) return *job;
      std::this_thread::sleep_for(5ms);
    }
  }

  testing::TempDir dir;
  std::unique_ptr<Store> store = std::make_unique<Store>(dir.File("jobs.db"));
  KindRegistry kinds;
  int services_made = 0;
};

TEST_F(ServiceTest, RunsJobsToSuccessWithProgress) {
  auto service = MakeService();
  service->Start();
  const auto id = Submit(*service, 3);
  const auto job = WaitFor(*service, id, JobState::kSucceeded);
  EXPECT_EQ(job.state, JobState::kSucceeded);
  EXPECT_EQ(job.progress, 1.0);
  EXPECT_EQ(job.attempt, 1);
  const auto result = json::parse(*service->Result(id, Principal::Local()));
  EXPECT_EQ(result["steps"], 3);
  EXPECT_EQ(result["spec_hash"], job.spec_hash);
  EXPECT_TRUE(result["wall_time_s"].get<double>() >= 0.03);
}

// A job that ends before a heartbeat carried its last report: the stored phase is final ("done")
// with the kind's last numbers, not an earlier phase (a succeeded nn_fk showed "data_set").
TEST_F(ServiceTest, ASucceededJobsPhaseIsDoneWithTheLastReportedNumbers) {
  auto service = MakeService(1, 10, 5.0);  // no heartbeat while the job runs
  service->Start();
  auto out = service->Submit({{"kind", "phased"}, {"spec", {{"steps", 3}}}}, std::nullopt,
                             Principal::Local());
  const auto id = std::get<SubmitResult>(out).job.id;
  const auto job = WaitFor(*service, id, JobState::kSucceeded);
  ASSERT_EQ(job.state, JobState::kSucceeded);
  ASSERT_TRUE(job.live);
  const auto live = json::parse(*job.live);
  EXPECT_EQ(live["phase"], "done");
  EXPECT_EQ(live["step"], 3);
}

// A cancelled job keeps the phase it ended in, with that phase's last numbers.
TEST_F(ServiceTest, ACancelledJobKeepsThePhaseItEndedIn) {
  auto service = MakeService(1, 10, 5.0);
  service->Start();
  auto out = service->Submit({{"kind", "phased"}, {"spec", {{"steps", 2}, {"hold", true}}}},
                             std::nullopt, Principal::Local());
  const auto id = std::get<SubmitResult>(out).job.id;
  ASSERT_EQ(WaitFor(*service, id, JobState::kRunning).state, JobState::kRunning);
  EXPECT_EQ(service->Cancel(id, Principal::Local()), CancelOutcome::kRequested);
  const auto job = WaitFor(*service, id, JobState::kCancelled);
  ASSERT_EQ(job.state, JobState::kCancelled);
  ASSERT_TRUE(job.live);
  const auto live = json::parse(*job.live);
  EXPECT_EQ(live["phase"], "step");
  EXPECT_EQ(live["step"], 2);
}

TEST_F(ServiceTest, CancelsARunningJobWithinASecond) {
  auto service = MakeService();
  service->Start();
  const auto id = Submit(*service, 1000, 5);  // would take 5 s
  ASSERT_EQ(WaitFor(*service, id, JobState::kRunning).state, JobState::kRunning);
  const auto asked = std::chrono::steady_clock::now();
  EXPECT_EQ(service->Cancel(id, Principal::Local()), CancelOutcome::kRequested);
  const auto job = WaitFor(*service, id, JobState::kCancelled);
  EXPECT_EQ(job.state, JobState::kCancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - asked, 1s);
  EXPECT_FALSE(service->Result(id, Principal::Local()));
}

TEST_F(ServiceTest, FailsAJobThatOutrunsItsTimeout) {
  auto service = MakeService();
  service->Start();
  const auto id =
      Submit(*service, 1000, 5, "slow_with_short_timeout");  // 5 s of work, 0.5 s allowed
  const auto job = WaitFor(*service, id, JobState::kFailed);
  ASSERT_EQ(job.state, JobState::kFailed);
  const auto error = json::parse(*job.error);
  EXPECT_EQ(error["reason"], "timeout");
}

TEST_F(ServiceTest, ShutdownRequeuesWhatDidNotFinishAndARestartCompletesIt) {
  std::string id;
  {
    auto service = MakeService(1);
    service->Start();
    id = Submit(*service, 40, 10);  // 0.4 s, inside the timeout
    ASSERT_EQ(WaitFor(*service, id, JobState::kRunning).state, JobState::kRunning);
    service->Stop(0.0);  // no grace: stop it now
    const auto job = *service->Get(id, Principal::Local());
    EXPECT_EQ(job.state, JobState::kQueued);
    EXPECT_EQ(job.attempt, 0) << "a shutdown is not a failed attempt";
  }
  auto restarted = MakeService(1);
  restarted->Start();
  const auto job = WaitFor(*restarted, id, JobState::kSucceeded);
  EXPECT_EQ(job.state, JobState::kSucceeded);
  EXPECT_EQ(job.attempt, 1);
}

TEST_F(ServiceTest, GracePeriodLetsRunningJobsFinish) {
  auto service = MakeService(1);
  service->Start();
  const auto id = Submit(*service, 10, 10);
  ASSERT_EQ(WaitFor(*service, id, JobState::kRunning).state, JobState::kRunning);
  service->Stop(5.0);
  EXPECT_EQ(service->Get(id, Principal::Local())->state, JobState::kSucceeded);
}

// A worker claims the job after the one it runs while short jobs keep coming (it never waits for
// a commit). The job claimed ahead keeps its lease while it waits, and is given back to the queue
// (attempt not counted) once the job before it has run past 0.5 s; a shutdown gives it back too.
TEST_F(ServiceTest, AJobClaimedAheadIsGivenBackWhenTheJobBeforeItRunsLong) {
  auto service = MakeService(1, 0.3);  // leases shorter than the long job
  auto accept = MakeService(0);
  // Queued before the worker starts, in this order: short jobs, a long one, the one after it.
  for (int i = 0; i < 3; ++i) Submit(*accept, 1, 1);
  const std::string long_job = Submit(*accept, 150, 10);  // 1.5 s, five leases
  const std::string after = Submit(*accept, 1, 1);
  service->Start();
  ASSERT_EQ(WaitFor(*service, long_job, JobState::kRunning).state, JobState::kRunning);
  std::this_thread::sleep_for(150ms);
  auto held = *service->Get(after, Principal::Local());
  EXPECT_EQ(held.state, JobState::kRunning) << "claimed ahead while the long job starts";
  std::this_thread::sleep_for(700ms);  // past the lease (0.3 s) and the 0.5 s hold
  held = *service->Get(after, Principal::Local());
  EXPECT_EQ(held.state, JobState::kQueued) << "given back for an idle worker";
  EXPECT_EQ(held.attempt, 0) << "its claim not counted";
  const auto job = WaitFor(*service, after, JobState::kSucceeded);
  EXPECT_EQ(job.state, JobState::kSucceeded);
  EXPECT_EQ(job.attempt, 1) << "never recovered from an expired lease and rerun";
  EXPECT_EQ(service->Get(long_job, Principal::Local())->attempt, 1);
}

TEST_F(ServiceTest, ShutdownGivesBackAJobClaimedAheadUncounted) {
  auto service = MakeService(1);
  std::vector<std::string> ids;
  for (int i = 0; i < 200; ++i) ids.push_back(Submit(*service, 1, 1));
  service->Start();
  ASSERT_EQ(WaitFor(*service, ids[20], JobState::kSucceeded).state, JobState::kSucceeded);
  service->Stop(0.0);
  int queued = 0;
  for (const auto& id : ids) {
    const auto job = *service->Get(id, Principal::Local());
    EXPECT_NE(job.state, JobState::kRunning) << id << ": nothing is left running";
    if (job.state == JobState::kQueued) {
      ++queued;
      EXPECT_EQ(job.attempt, 0) << id;
    }
  }
  EXPECT_GT(queued, 0);
}

TEST(StoreClaimAhead, TakesAJobOnlyWhileEnoughAreQueued) {
  testing::TempDir dir;
  Store store(dir.File("jobs.db"));
  const auto add = [&](int n) {
    NewJob job;
    job.kind = "slow";
    job.spec = "{\"n\":" + std::to_string(n) + "}";
    job.spec_hash = job.request_hash = job.spec;
    job.engine_version = "test";
    job.timeout_s = 60;
    return store.Insert(job).job.id;
  };
  const std::string a = add(1);
  EXPECT_FALSE(store.FinishAndClaimAsync(nullptr, "w", 10, 2).Get().next)
      << "one queued, two wanted: left for an idle worker";
  const std::string b = add(2);
  std::string told;
  auto out =
      store.FinishAndClaimAsync(nullptr, "w", 10, 2, [&](const JobRecord& j) { told = j.id; })
          .Get();
  ASSERT_TRUE(out.next);
  EXPECT_EQ(out.next->id, a) << "oldest first";
  EXPECT_EQ(told, a) << "on_claim heard of it";
  EXPECT_FALSE(store.FinishAndClaimAsync(nullptr, "w", 10, 2).Get().next);
  EXPECT_EQ(store.FinishAndClaimAsync(nullptr, "w", 10, 1).Get().next->id, b);
}

TEST_F(ServiceTest, AJobOfALostWorkerIsRetriedAfterItsLease) {
  auto accept_only = MakeService(0);
  const auto id = Submit(*accept_only, 2);
  ASSERT_TRUE(store->ClaimNext("crashed-worker", 0.2));  // claimed, then the worker "dies"
  auto service = MakeService(1);
  service->Start();
  const auto job = WaitFor(*service, id, JobState::kSucceeded);
  EXPECT_EQ(job.state, JobState::kSucceeded);
  EXPECT_EQ(job.attempt, 2);
}

TEST_F(ServiceTest, RejectsAnInvalidSpecBeforeQueueing) {
  auto service = MakeService(0);
  auto out = service->Submit({{"kind", "slow"}, {"spec", {{"steps", 0}}}}, std::nullopt,
                             Principal::Local());
  ASSERT_TRUE(std::holds_alternative<Problem>(out));
  const auto& p = std::get<Problem>(out);
  EXPECT_EQ(StoredStatus(p.code), 422);
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].path, "/spec/steps");
  EXPECT_EQ(store->CountByState()["queued"], 0);
}

// Group commit, at the store: a worker's batch of finishes is one write and one commit, and each
// finish applies only where the worker still holds the lease (the others write nothing).
TEST(StoreGroupCommit, FinishesABatchInOneCommitAndOnlyWhereTheLeaseIsHeld) {
  testing::TempDir dir;
  Store store(dir.File("jobs.db"));
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    NewJob job;
    job.kind = "slow";
    job.spec = "{\"n\":" + std::to_string(i) + "}";
    job.spec_hash = job.request_hash = job.spec;
    job.engine_version = "test";
    job.timeout_s = 60;
    ids.push_back(store.Insert(job).job.id);
  }
  for (int i = 0; i < 5; ++i) ASSERT_EQ(store.ClaimNext("w", 10)->id, ids[i]);
  // The last one's lease expires and another worker holds it by the time "w" finishes it.
  ASSERT_EQ(store.ClaimNext("w", -1)->id, ids[5]);
  ASSERT_EQ(store.RecoverExpired(3).first, 1);
  ASSERT_EQ(store.ClaimNext("other", 10)->id, ids[5]);
  std::vector<Store::Finish> finishes(ids.size());
  std::vector<Store::Finish*> batch;
  for (size_t i = 0; i < ids.size(); ++i) {
    finishes[i].id = ids[i];
    finishes[i].state = JobState::kSucceeded;
    finishes[i].result = "{\"x\":" + std::to_string(i) + "}";
    batch.push_back(&finishes[i]);
  }
  const auto commits = store.Stats().normal_commits;
  const auto out = store.FinishAndClaimBatchAsync(batch, "w", 10, 0, 0).Get();
  EXPECT_EQ(store.Stats().normal_commits, commits + 1) << "six finishes, one commit";
  ASSERT_EQ(out.finished.size(), ids.size());
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(out.finished[i]) << i;
    EXPECT_EQ(store.Get(ids[i], Scope::All())->state, JobState::kSucceeded) << i;
    EXPECT_EQ(*store.GetResult(ids[i], Scope::All()), "{\"x\":" + std::to_string(i) + "}");
  }
  EXPECT_FALSE(out.finished[5]) << "its lease was lost: nothing written";
  const auto lost = *store.Get(ids[5], Scope::All());
  EXPECT_EQ(lost.state, JobState::kRunning);
  EXPECT_EQ(lost.lease_owner, "other");
  EXPECT_FALSE(store.GetResult(ids[5], Scope::All()));
}

// A batch of claims takes the oldest jobs, at most max_claims, and at most one n-th of the queue
// for min_claimable n (the rest is left for the idle workers).
TEST(StoreGroupCommit, ABatchOfClaimsLeavesAShareForTheOtherWorkers) {
  testing::TempDir dir;
  Store store(dir.File("jobs.db"));
  std::vector<std::string> ids;
  for (int i = 0; i < 9; ++i) {
    NewJob job;
    job.kind = "slow";
    job.spec = "{\"n\":" + std::to_string(i) + "}";
    job.spec_hash = job.request_hash = job.spec;
    job.engine_version = "test";
    job.timeout_s = 60;
    ids.push_back(store.Insert(job).job.id);
  }
  std::vector<std::string> told;
  auto out = store
                 .FinishAndClaimBatchAsync({}, "w", 10, 3, 1,
                                           [&](const JobRecord& j) { told.push_back(j.id); })
                 .Get();
  ASSERT_EQ(out.next.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out.next[i].id, ids[i]) << "oldest first";
  EXPECT_EQ(told, (std::vector<std::string>{ids[0], ids[1], ids[2]}));
  // Six queued, two workers: at most three, and with max_claims 10 still three.
  EXPECT_EQ(store.FinishAndClaimBatchAsync({}, "w", 10, 10, 2).Get().next.size(), 3u);
  // Three queued, two workers: one.
  EXPECT_EQ(store.FinishAndClaimBatchAsync({}, "w", 10, 10, 2).Get().next.size(), 1u);
  EXPECT_EQ(store.CountByState()["queued"], 2);
}

// Group commit, through the workers: short jobs are finished many to a commit (one commit per job
// before), each once.
TEST_F(ServiceTest, ShortJobsAreFinishedManyToACommit) {
  auto accept = MakeService(0);
  const int jobs = 300;
  std::vector<std::string> ids;
  for (int i = 0; i < jobs; ++i) ids.push_back(Submit(*accept, 1, 0));
  const auto before = store->Stats();
  auto service = MakeService(2);
  service->Start();
  ASSERT_EQ(WaitFor(*service, ids.back(), JobState::kSucceeded).state, JobState::kSucceeded);
  for (const auto& id : ids) {
    const auto job = WaitFor(*service, id, JobState::kSucceeded);
    EXPECT_EQ(job.state, JobState::kSucceeded) << id;
    EXPECT_EQ(job.attempt, 1) << id;
  }
  const auto after = store->Stats();
  const auto commits =
      (after.normal_commits - before.normal_commits) + (after.full_commits - before.full_commits);
  EXPECT_LT(commits, static_cast<std::uint64_t>(jobs / 5))
      << "claims, finishes and heartbeats of " << jobs << " short jobs";
}

}  // namespace
}  // namespace cablessail::jobs
