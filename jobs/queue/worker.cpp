// The local workers' loop (README "Design": leases, claim ahead, group commit): each worker claims
// a batch of queued jobs, runs them, and has the writer finish the batch and claim the next one in
// one transaction while the batch's last job runs.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <iterator>
#include <limits>

#include "jobs/queue/service.hpp"

namespace cablessail::jobs {

void JobService::WorkerLoop() {
  std::vector<Ended> done;      // run by this worker, not written yet
  std::deque<JobRecord> ahead;  // claimed and registered, not run yet
  double last_run_s = std::numeric_limits<double>::infinity();  // how long the last job ran
  for (;;) {
    std::uint64_t seen = 0;  // read before claiming, so a submission racing the claim is not missed
    bool claim = false;
    {
      std::lock_guard lock(mutex_);
      claim = claiming_;
      seen = work_signals_;
      if (!claim && done.empty() && ahead.empty()) return;
      if (claim && ahead.empty())
        ++claims_in_flight_;  // Stop() waits for these too: a just-claimed job gets its grace
    }
    if (!ahead.empty() && claim) {
      RunAhead(done, ahead, last_run_s);
      continue;
    }
    // Shutting down: the jobs claimed ahead go back to the queue, their attempts not counted.
    for (const JobRecord& job : ahead) {
      Ended& requeue = done.emplace_back();
      requeue.finish.id = job.id;
      requeue.finish.state = JobState::kQueued;
      requeue.kind = job.kind;
      requeue.label = "requeued";
    }
    ahead.clear();
    Store::BatchOutcome out;
    std::exception_ptr write_error;
    try {
      out = store_
                .FinishAndClaimBatchAsync(FinishesOf(done), options_.owner, options_.lease_s, 1,
                                          claim ? 1 : 0)
                .Get();
    } catch (...) {
      write_error = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      if (claim) --claims_in_flight_;
      if (!write_error) {
        for (const Ended& e : done) running_.erase(e.finish.id);
      }
      for (const JobRecord& job : out.next) Register(job);
      idle_.notify_all();
    }
    if (write_error) {
      if (done.empty()) LogWriteError("claim", write_error);
      FinishEach(done, write_error);  // (returns once each is written or given up)
    } else {
      ObserveFinished(done, out.finished);
    }
    done.clear();
    if (!out.next.empty()) {
      ahead.assign(std::make_move_iterator(out.next.begin()),
                   std::make_move_iterator(out.next.end()));
      // Run it now, even if a shutdown began meanwhile: it was claimed before, and a running job
      // gets its grace (the top of the loop would give it back unrun).
      RunAhead(done, ahead, last_run_s);
      continue;
    }
    if (!claim) continue;  // (returns at the top once nothing is left to finish)
    std::unique_lock lock(mutex_);
    // Submissions signal; the timeout catches jobs requeued by recovery or other processes.
    wake_.wait_for(lock, std::chrono::milliseconds(write_error ? 1000 : 250),
                   [&] { return !claiming_ || work_signals_ != seen; });
  }
}

std::vector<Store::Finish*> JobService::FinishesOf(std::vector<Ended>& ended) {
  std::vector<Store::Finish*> finishes;
  finishes.reserve(ended.size());
  for (Ended& e : ended) finishes.push_back(&e.finish);
  return finishes;
}

void JobService::ObserveFinished(const std::vector<Ended>& ended,
                                 const std::vector<bool>& finished) {
  for (size_t i = 0; i < ended.size(); ++i) {
    metrics_.ObserveJob(ended[i].project, ended[i].kind, finished.at(i) ? ended[i].label : "lost",
                        ended[i].seconds);
  }
}

void JobService::LogWriteError(const char* what, const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cablessail: %s failed: %s\n", what, e.what());
  }
}

void JobService::FinishEach(std::vector<Ended>& ended, const std::exception_ptr& error) {
  if (ended.size() == 1) return FinishWithRetries(ended[0], error);
  // One failed finish rolled the whole batch back: each is written alone, so only the one that
  // cannot be written is retried or failed (KeepForRetry), not its neighbours.
  for (Ended& e : ended) {
    std::exception_ptr own;
    try {
      const auto out = store_.FinishAndClaim(&e.finish, options_.owner, options_.lease_s, false);
      std::lock_guard lock(mutex_);
      running_.erase(e.finish.id);
      idle_.notify_all();
      metrics_.ObserveJob(e.project, e.kind, out.finished ? e.label : "lost", e.seconds);
      continue;
    } catch (...) {
      own = std::current_exception();
    }
    FinishWithRetries(e, own);
  }
}

int JobService::BatchSize(double last_run_s) {
  if (!(last_run_s > 0.0)) return kMaxBatch;
  return static_cast<int>(std::clamp(kBatchSeconds / last_run_s, 1.0, double{kMaxBatch}));
}

std::shared_ptr<JobService::Running> JobService::Register(const JobRecord& job) {
  auto running = std::make_shared<Running>();
  running->cancel = job.cancel_requested;
  running_[job.id] = running;
  return running;
}

bool JobService::WaitToRetry(Ended& ended) {
  std::unique_lock lock(mutex_);
  wake_.wait_for(lock, std::chrono::duration<double>(options_.store_retry_s),
                 [this] { return abort_running_.load(); });
  if (!abort_running_) return true;
  // Shutting down with the disk still full: the lease expires and the job reruns later.
  std::fprintf(stderr, "cablessail: giving up writing job %s\n", ended.finish.id.c_str());
  store_.DiscardStaged(ended.finish);
  running_.erase(ended.finish.id);
  idle_.notify_all();
  return false;
}

void JobService::RunAhead(std::vector<Ended>& done, std::deque<JobRecord>& ahead,
                          double& last_run_s) {
  const JobRecord job = std::move(ahead.front());
  ahead.pop_front();
  std::shared_ptr<Running> running;
  // Group commit: the jobs of a batch are finished in one write, queued as its last job starts,
  // with the claim of the next batch, so the worker never waits for a commit and K short jobs
  // cost one. Claims ahead only after a short job (the jobs claimed wait for this one to end) and
  // while at least one job per worker is queued (none held back from an idle worker).
  const bool last_of_batch = ahead.empty();
  int min_claimable = 0, max_claims = 0;
  {
    std::lock_guard lock(mutex_);
    running = running_.at(job.id);
    if (last_of_batch && claiming_ && last_run_s < kClaimAheadMaxRunSeconds) {
      min_claimable = options_.workers;
      max_claims = BatchSize(last_run_s);
      ++claims_in_flight_;
    }
  }
  std::vector<Ended> finishing;
  if (last_of_batch) finishing.swap(done);
  std::optional<Store::PendingBatch> pending;
  std::exception_ptr write_error;
  // The entries the claims registered, in claim order: a failed commit unregisters exactly those
  // (another worker may hold the same jobs by then).
  auto registered = std::make_shared<std::vector<std::shared_ptr<Running>>>();
  if (!finishing.empty() || min_claimable > 0) {
    try {
      // The jobs claimed ahead are registered at once: their leases are renewed while this runs.
      pending = store_.FinishAndClaimBatchAsync(FinishesOf(finishing), options_.owner,
                                                options_.lease_s, max_claims, min_claimable,
                                                [this, registered](const JobRecord& claimed) {
                                                  std::lock_guard lock(mutex_);
                                                  registered->push_back(Register(claimed));
                                                });
    } catch (...) {  // staging a result artifact, or the store closing
      write_error = std::current_exception();
    }
  }
  Store::BatchOutcome out;
  bool collected = false;
  const auto collect = [&] {
    if (collected || !pending) return;
    collected = true;
    try {
      out = pending->Get();
    } catch (...) {
      write_error = std::current_exception();
    }
  };
  // Once this job has run past the threshold, the jobs claimed ahead are not held behind it: they
  // go back to the queue (their attempts not counted) for an idle worker.
  bool checked_hold = false;
  const auto give_back_held = [&](double elapsed_s) {
    if (checked_hold || elapsed_s < kClaimAheadMaxRunSeconds) return;
    if (min_claimable == 0 && ahead.empty()) return;
    checked_hold = true;
    collect();
    for (auto& next : out.next) ahead.push_back(std::move(next));
    out.next.clear();
    GiveBack(ahead);
  };
  try {
    done.push_back(RunJob(job, running, give_back_held));
  } catch (...) {  // (fatal for the worker; the writer must not keep `finishing` meanwhile)
    collect();
    std::lock_guard lock(mutex_);
    if (min_claimable > 0) --claims_in_flight_;
    throw;
  }
  last_run_s = done.back().seconds;
  collect();
  {
    std::lock_guard lock(mutex_);
    if (min_claimable > 0) --claims_in_flight_;
    if (!write_error) {
      for (const Ended& e : finishing) {
        // (unless a claim took the same job again: a requeued finish, then claimed once more)
        const bool reclaimed =
            std::any_of(out.next.begin(), out.next.end(),
                        [&](const JobRecord& next) { return next.id == e.finish.id; });
        if (!reclaimed) running_.erase(e.finish.id);
      }
    } else if (pending) {
      const auto& claimed = pending->claimed();
      for (size_t i = 0; i < claimed.size() && i < registered->size(); ++i) {
        const auto it = running_.find(claimed[i].id);
        if (it != running_.end() && it->second == (*registered)[i]) running_.erase(it);
      }
    }
    idle_.notify_all();
  }
  for (auto& next : out.next) ahead.push_back(std::move(next));
  if (finishing.empty()) return;
  if (!write_error) return ObserveFinished(finishing, out.finished);
  // The batch's finishes were not written: write them now, before the job that just ran.
  FinishEach(finishing, write_error);
}

void JobService::GiveBack(std::deque<JobRecord>& held) {
  if (held.empty()) return;
  std::vector<Store::Finish> requeues(held.size());
  std::vector<Store::Finish*> finishes;
  for (size_t i = 0; i < held.size(); ++i) {
    requeues[i].id = held[i].id;
    requeues[i].state = JobState::kQueued;
    finishes.push_back(&requeues[i]);
  }
  Store::BatchOutcome out;
  try {
    out = store_.FinishAndClaimBatchAsync(finishes, options_.owner, 0, 0, 0).Get();
  } catch (const std::exception& e) {  // still ours: they run after the job before them
    std::fprintf(stderr, "cablessail: could not give back %zu job(s): %s\n", held.size(), e.what());
    return;
  }
  // (A lease lost meanwhile, out.finished false: that job is not ours to run either.)
  std::lock_guard lock(mutex_);
  for (const JobRecord& job : held) running_.erase(job.id);
  held.clear();
  ++work_signals_;
  wake_.notify_all();
}

void JobService::FinishWithRetries(Ended& ended, std::exception_ptr error) {
  for (;;) {
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      if (!KeepForRetry(ended, e)) {
        std::lock_guard lock(mutex_);
        running_.erase(ended.finish.id);  // its lease expires and recovery requeues it
        return;
      }
      if (!WaitToRetry(ended)) return;
    }
    try {
      const auto done =
          store_.FinishAndClaim(&ended.finish, options_.owner, options_.lease_s, false);
      std::lock_guard lock(mutex_);
      running_.erase(ended.finish.id);
      idle_.notify_all();
      metrics_.ObserveJob(ended.project, ended.kind, done.finished ? ended.label : "lost",
                          ended.seconds);
      return;
    } catch (...) {
      error = std::current_exception();
    }
  }
}

bool JobService::KeepForRetry(Ended& ended, const std::exception& error) {
  const auto* sqlite = dynamic_cast<const SqliteError*>(&error);
  const bool transient = sqlite && (sqlite->disk_full() || sqlite->code == SQLITE_BUSY ||
                                    sqlite->code == SQLITE_IOERR);
  if (transient) {
    if (!ended.retrying) {
      std::fprintf(stderr, "cablessail: cannot write job %s (%s); keeping it and retrying\n",
                   ended.finish.id.c_str(), error.what());
    }
    ended.retrying = true;
    return true;
  }
  if (ended.finish.state == JobState::kSucceeded) {
    // This result can never be written (e.g. too big for SQLite): fail the job once, saying why.
    Problem p = MakeProblem(Code::kInternal,
                            std::string("the result could not be stored: ") + error.what());
    p.title = "Job failed";
    p.reason = "error";
    ended.finish.state = JobState::kFailed;
    ended.label = StateName(JobState::kFailed);
    store_.DiscardStaged(ended.finish);  // a failed job has no result: no row, no file
    ended.finish.result.reset();
    ended.finish.artifact.reset();
    ended.finish.numbers.reset();
    ended.finish.collected.reset();
    ended.finish.live.reset();  // not "done": the heartbeat's last report stays
    ended.finish.error = p.ToJson().dump();
    return true;
  }
  std::fprintf(stderr, "cablessail: finish of job %s failed: %s\n", ended.finish.id.c_str(),
               error.what());
  return false;  // the lease expires and recovery requeues the job
}

}  // namespace cablessail::jobs
