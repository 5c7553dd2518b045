#include "jobs/service.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "jobs/canonical.hpp"
#include "jobs/request.hpp"

namespace cablessail::jobs {
namespace {

json ParseOrNull(const std::optional<std::string>& text) {
  return text ? json::parse(*text) : json(nullptr);
}

json OptString(const std::optional<std::string>& s) { return s ? json(*s) : json(nullptr); }

}  // namespace

json JobToJson(const JobRecord& job, bool with_spec);

namespace {

std::string DefaultOwner() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

}  // namespace

std::string JobJsonText(const JobRecord& job) {
  json j = JobToJson(job, /*with_spec=*/false);
  std::string text = j.dump();
  // Keys are sorted and strings escaped, so the first "spec":null is the key, not string content.
  static const std::string kPlaceholder = "\"spec\":null";
  const auto at = text.find(kPlaceholder);
  text.replace(at, kPlaceholder.size(), "\"spec\":" + job.spec);
  return text;
}

json JobToJson(const JobRecord& job) { return JobToJson(job, true); }

json JobToJson(const JobRecord& job, bool with_spec) {
  return {{"id", job.id},
          {"kind", job.kind},
          {"state", job.state},
          {"progress", job.progress},
          {"spec", with_spec ? json::parse(job.spec) : json(nullptr)},
          {"spec_hash", job.spec_hash},
          {"engine_version", job.engine_version},
          {"created_at", job.created_at},
          {"started_at", OptString(job.started_at)},
          {"finished_at", OptString(job.finished_at)},
          {"attempt", job.attempt},
          {"cancel_requested", job.cancel_requested},
          {"error", ParseOrNull(job.error)},
          {"name", OptString(job.name)},
          {"tags", json::parse(job.tags)},
          {"links",
           {{"self", "/v1/jobs/" + job.id},
            {"result", "/v1/jobs/" + job.id + "/result"},
            {"cancel", "/v1/jobs/" + job.id + "/cancel"}}}};
}

JobService::JobService(Store& store, const KindRegistry& kinds, ServiceOptions options)
    : store_(store), kinds_(kinds), options_(std::move(options)) {
  if (options_.workers < 0) {
    options_.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  if (options_.owner.empty()) options_.owner = DefaultOwner();
}

JobService::~JobService() { Stop(0.0); }

void JobService::Start() {
  const auto [requeued, failed] = store_.RecoverExpired(options_.max_attempts);
  if (requeued + failed > 0) {
    std::fprintf(stderr, "cablessail: recovered %d job(s) with expired leases, %d failed\n",
                 requeued, failed);
  }
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { WorkerLoop(); });
  heartbeat_ = std::thread([this] { HeartbeatLoop(); });
}

void JobService::Stop(double grace_s) {
  {
    std::unique_lock lock(mutex_);
    if (stopped_) return;
    stopped_ = true;
    claiming_ = false;
    wake_.notify_all();
    idle_.wait_for(lock, std::chrono::duration<double>(grace_s),
                   [this] { return running_.empty() && claims_in_flight_ == 0; });
    abort_running_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
  if (heartbeat_.joinable()) heartbeat_.join();
}

std::variant<SubmitResult, Problem> JobService::Submit(
    const json& body, const std::optional<std::string>& idempotency_key) {
  auto parsed = ParseJobRequest(body, kinds_);
  if (auto* problem = std::get_if<Problem>(&parsed)) return *problem;
  auto& request = std::get<JobRequest>(parsed);
  NewJob job;
  job.kind = request.kind->name();
  job.spec = CanonicalJson(request.spec);
  job.spec_hash = request.spec_hash;
  job.engine_version = EngineVersion();
  job.name = request.name;
  job.tags = request.tags;
  job.timeout_s = std::min(request.kind->default_timeout_s(), options_.max_timeout_s);
  job.idempotency_key = idempotency_key;
  job.request_hash = request.request_hash;
  auto outcome = store_.Insert(job);
  if (outcome.status == InsertOutcome::Status::kKeyConflict) {
    return MakeProblem(Code::kUnprocessable,
                       "Idempotency-Key was already used with a different request body",
                       {{"", "differs from the request first sent with this Idempotency-Key"}});
  }
  if (outcome.status == InsertOutcome::Status::kCreated) {
    {
      std::lock_guard lock(mutex_);
      ++work_signals_;
    }
    wake_.notify_all();
  }
  return SubmitResult{std::move(outcome.job), outcome.status == InsertOutcome::Status::kCreated};
}

CancelOutcome JobService::Cancel(const std::string& id) {
  const CancelOutcome outcome = store_.RequestCancel(id);
  if (outcome == CancelOutcome::kRequested) {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(id); it != running_.end()) it->second->cancel = true;
  }
  return outcome;
}

void JobService::WorkerLoop() {
  std::optional<Ended> ended;  // the job this worker just ran, to be finished with the next claim
  for (;;) {
    std::uint64_t seen = 0;  // read before claiming, so a submission racing the claim is not missed
    bool claim = false;
    {
      std::lock_guard lock(mutex_);
      claim = claiming_;
      seen = work_signals_;
      if (!claim && !ended) return;
      if (claim)
        ++claims_in_flight_;  // Stop() waits for these too: a just-claimed job gets its grace
    }
    Store::FinishOutcome out;
    bool write_failed = false;
    try {
      out = store_.FinishAndClaim(ended ? &ended->finish : nullptr, options_.owner,
                                  options_.lease_s, claim);
    } catch (const std::exception& e) {
      write_failed = true;
      if (ended && !KeepForRetry(*ended, e)) ended.reset();
      if (!ended) std::fprintf(stderr, "cablessail: claim failed: %s\n", e.what());
    }
    std::shared_ptr<Running> running;
    {
      std::lock_guard lock(mutex_);
      if (claim) --claims_in_flight_;
      // A finish kept for retry stays registered, so the heartbeat keeps renewing its lease.
      if (ended && !write_failed) running_.erase(ended->finish.id);
      if (out.next) {
        running = std::make_shared<Running>();
        running->cancel = out.next->cancel_requested;
        running_[out.next->id] = running;
      }
      idle_.notify_all();
    }
    if (write_failed) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::duration<double>(options_.store_retry_s),
                     [this] { return abort_running_.load(); });
      if (ended && abort_running_) {
        // Shutting down with the disk still full: the lease expires and the job reruns later.
        std::fprintf(stderr, "cablessail: giving up writing job %s\n", ended->finish.id.c_str());
        running_.erase(ended->finish.id);
        idle_.notify_all();
        ended.reset();
      }
      continue;
    }
    if (ended) {
      metrics_.ObserveJob(ended->kind, out.finished ? ended->label : "lost", ended->seconds);
      ended.reset();
    }
    if (out.next) {
      ended = RunJob(*out.next, running);
      continue;
    }
    if (!claim) return;
    std::unique_lock lock(mutex_);
    // Submissions signal; the timeout catches jobs requeued by recovery or other processes.
    wake_.wait_for(lock, std::chrono::milliseconds(250),
                   [&] { return !claiming_ || work_signals_ != seen; });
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
  if (ended.finish.state == "succeeded") {
    // This result can never be written (e.g. too big for SQLite): fail the job once, saying why.
    Problem p = MakeProblem(Code::kInternal,
                            std::string("the result could not be stored: ") + error.what());
    p.title = "Job failed";
    p.reason = "error";
    ended.finish.state = ended.label = "failed";
    ended.finish.result.reset();
    ended.finish.error = p.ToJson().dump();
    return true;
  }
  std::fprintf(stderr, "cablessail: finish of job %s failed: %s\n", ended.finish.id.c_str(),
               error.what());
  return false;  // the lease expires and recovery requeues the job
}

JobService::Ended JobService::RunJob(const JobRecord& job,
                                     const std::shared_ptr<Running>& running) {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline =
      start + std::chrono::duration<double>(std::min(job.timeout_s, options_.max_timeout_s));
  bool timed_out = false;
  Ended ended;
  ended.kind = job.kind;
  ended.finish.id = job.id;
  ended.finish.state = "failed";
  const auto fail = [&](Problem p) {
    ended.finish.state = "failed";
    ended.finish.error = p.ToJson().dump();
    ended.label = "failed";
  };
  const JobKind* kind = kinds_.Find(job.kind);
  if (kind == nullptr) {
    Problem p = MakeProblem(Code::kInternal, "this server has no kind '" + job.kind + "'");
    p.reason = "error";
    fail(p);
  } else {
    RunContext context;
    context.progress = [&](double fraction) {
      running->progress = std::clamp(fraction, 0.0, 1.0);
      if (std::chrono::steady_clock::now() > deadline) timed_out = true;
      return !(running->cancel || abort_running_ || timed_out);
    };
    RunOutcome outcome = kind->Run(json::parse(job.spec), context);
    if (outcome.result) {
      ended.finish.state = ended.label = "succeeded";
      ended.finish.result = outcome.result->dump();
      if (ended.finish.result->size() > options_.max_result_bytes) {
        Problem p = MakeProblem(Code::kUnprocessable,
                                "the result is " + std::to_string(ended.finish.result->size()) +
                                    " bytes, more than this server stores (" +
                                    std::to_string(options_.max_result_bytes) +
                                    "); ask for fewer points or outputs");
        p.title = "Job failed";
        p.reason = "result_too_large";
        ended.finish.result.reset();
        fail(p);
      }
    } else if (outcome.cancelled && running->cancel) {
      ended.finish.state = ended.label = "cancelled";
    } else if (outcome.cancelled && timed_out) {
      Problem p = MakeProblem(Code::kUnprocessable, "the job ran longer than its timeout of " +
                                                        std::to_string(job.timeout_s) + " s");
      p.title = "Job failed";
      p.reason = "timeout";
      fail(p);
    } else if (outcome.cancelled) {
      ended.finish.state = "queued";  // server shutting down: back to the queue
      ended.label = "requeued";
    } else {
      fail(outcome.error);
    }
  }
  ended.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ended;
}

void JobService::HeartbeatLoop() {
  auto last_recovery = std::chrono::steady_clock::now();
  bool heartbeat_failing = false;
  for (;;) {
    std::map<std::string, double> progress;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::duration<double>(options_.heartbeat_s),
                     [this] { return abort_running_ || (!claiming_ && running_.empty()); });
      if (!claiming_ && running_.empty()) return;
      for (const auto& [id, r] : running_) progress[id] = r->progress;
    }
    try {
      const auto cancel = store_.Heartbeat(options_.owner, progress, options_.lease_s);
      std::lock_guard lock(mutex_);
      for (const auto& id : cancel) {
        if (auto it = running_.find(id); it != running_.end()) it->second->cancel = true;
      }
      heartbeat_failing = false;
    } catch (const std::exception& e) {
      if (!heartbeat_failing) std::fprintf(stderr, "cablessail: heartbeat failed: %s\n", e.what());
      heartbeat_failing = true;  // reported once per outage, not twice a second
    }
    if (std::chrono::steady_clock::now() - last_recovery > std::chrono::seconds(1)) {
      last_recovery = std::chrono::steady_clock::now();
      try {
        if (store_.RecoverExpired(options_.max_attempts).first > 0) {
          std::lock_guard lock(mutex_);
          ++work_signals_;
          wake_.notify_all();
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "cablessail: recovery failed: %s\n", e.what());
      }
    }
    std::lock_guard lock(mutex_);
    if (abort_running_ && running_.empty()) return;
  }
}

}  // namespace cablessail::jobs
