#include "jobs/queue/service.hpp"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <set>
#include <string_view>

#include "jobs/core/canonical.hpp"
#include "jobs/core/request.hpp"
#include "jobs/queue/stored_results.hpp"

namespace cablessail::jobs {

void KeepFreedMemoryForReuse() { mallopt(M_TRIM_THRESHOLD, 64 << 20); }

namespace {

std::string DefaultOwner() {
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + ":" + std::to_string(getpid());
}

}  // namespace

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
  if (remote_) remote_->Start();
}

void JobService::AttachExecutor(std::unique_ptr<Executor> executor, ExecutorRouting routing) {
  remote_ = std::move(executor);
  routing_ = std::move(routing);
  routing_.slurm_configured = remote_ != nullptr;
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
  if (remote_) remote_->Stop();  // what it handed out runs on; a restart re-attaches
}

std::variant<SubmitResult, Problem> JobService::Submit(
    const json& request_body, const std::optional<std::string>& idempotency_key,
    const Principal& who) {
  json scratch;
  const json& body = WithoutExecutor(request_body, scratch);
  auto parsed = ParseJobRequest(body, kinds_, options_.work);
  if (auto* problem = std::get_if<Problem>(&parsed)) return *problem;
  auto& request = std::get<JobRequest>(parsed);
  auto executor = ChooseExecutor(request_body, request.kind->name(), 0, routing_);
  if (auto* problem = std::get_if<Problem>(&executor)) return *problem;
  NewJob job;
  job.executor = std::get<std::string>(executor);
  job.kind = request.kind->name();
  job.spec = CanonicalJson(request.spec);
  job.spec_hash = request.spec_hash;
  job.engine_version = EngineVersion();
  job.name = request.name;
  job.tags = request.tags;
  job.timeout_s = std::min(request.kind->default_timeout_s(), options_.max_timeout_s);
  job.idempotency_key = idempotency_key;
  job.request_hash = request.request_hash;
  job.project = who.home_project();
  job.created_by = who.user;
  auto outcome = store_.Insert(job);
  if (outcome.status == InsertOutcome::Status::kKeyConflict) {
    return MakeProblem(Code::kUnprocessable,
                       "Idempotency-Key was already used with a different request body",
                       {{"", "differs from the request first sent with this Idempotency-Key"}});
  }
  if (outcome.status == InsertOutcome::Status::kCreated) Signal(job.executor);
  return SubmitResult{std::move(outcome.job), outcome.status == InsertOutcome::Status::kCreated};
}

void JobService::Signal(const std::string& executor) {
  if (executor == "local") {
    SignalWork();
  } else if (remote_) {
    remote_->Wake();
  }
}

void JobService::SignalWork() {
  {
    std::lock_guard lock(mutex_);
    ++work_signals_;
  }
  wake_.notify_all();
}

std::vector<NewSweepChild> JobService::ToNewChildren(PreparedSweep& prepared,
                                                     const std::string& project) {
  std::vector<NewSweepChild> children;
  children.reserve(prepared.children.size());
  for (auto& c : prepared.children) {
    children.push_back({c.index, c.values.dump(), std::move(c.spec), std::move(c.spec_hash),
                        std::nullopt, std::nullopt});
  }
  prepared.children.clear();
  if (prepared.definition.reuse) LinkReusable(prepared.definition, project, children);
  return children;
}

void JobService::LinkReusable(const SweepDefinition& d, const std::string& project,
                              std::vector<NewSweepChild>& children) {
  const std::string version = EngineVersion();
  for (auto& c : children) {
    auto found = store_.FindReusable(c.spec_hash, version, project);
    if (!found) continue;
    c.reused_from = found->job_id;
    c.collected = CollectValues(json::parse(found->result), d.collect).dump();
  }
}

std::variant<SweepSubmitResult, Problem> JobService::SubmitSweep(
    const json& request_body, const std::optional<std::string>& idempotency_key,
    const Principal& who) {
  json scratch;
  const json& body = WithoutExecutor(request_body, scratch);
  auto parsed = ParseSweepRequest(body, kinds_, SweepLimits{options_.max_sweep_points});
  if (auto* problem = std::get_if<Problem>(&parsed)) return *problem;
  auto& prepared = std::get<PreparedSweep>(parsed);
  auto executor = ChooseExecutor(request_body, prepared.definition.kind,
                                 prepared.definition.PointCount(), routing_);
  if (auto* problem = std::get_if<Problem>(&executor)) return *problem;
  NewSweep sweep;
  sweep.executor = std::get<std::string>(executor);
  sweep.kind = prepared.definition.kind;
  sweep.definition = prepared.definition.ToJson().dump();
  sweep.engine_version = EngineVersion();
  sweep.name = prepared.definition.name;
  sweep.tags = prepared.definition.tags;
  sweep.max_parallel = prepared.definition.max_parallel;
  sweep.points = prepared.definition.PointCount();
  sweep.timeout_s = std::min(prepared.timeout_s, options_.max_timeout_s);
  sweep.idempotency_key = idempotency_key;
  sweep.request_hash = prepared.request_hash;
  sweep.project = who.home_project();
  sweep.created_by = who.user;
  const std::vector<double> work = ChildWork(prepared);
  sweep.children = ToNewChildren(prepared, sweep.project);
  if (auto refused = AdmitSweepChildren(work, sweep.children, sweep.project)) return *refused;
  const size_t points = sweep.children.size();
  auto outcome = store_.InsertSweep(sweep);
  sweep.children = {};
  // A large sweep's specs were built and freed in one burst; hand those pages back to the system
  // rather than keep the high-water mark (glibc keeps freed heap otherwise).
  if (points > 1000) malloc_trim(0);
  if (outcome.status == SweepInsertOutcome::Status::kKeyConflict) {
    return MakeProblem(Code::kUnprocessable,
                       "Idempotency-Key was already used with a different request body",
                       {{"", "differs from the request first sent with this Idempotency-Key"}});
  }
  const bool created = outcome.status == SweepInsertOutcome::Status::kCreated;
  if (created) Signal(sweep.executor);
  return SweepSubmitResult{std::move(*outcome.sweep), created};
}

std::optional<SweepTableData> JobService::SweepTable(const std::string& id, const Principal& who) {
  const auto sweep = store_.GetSweep(id, who.scope());
  if (!sweep) return std::nullopt;
  SweepTableData data{SweepDefinition::FromJson(json::parse(sweep->definition)), {}};
  for (auto& r : store_.SweepTable(id)) {
    data.rows.push_back({r.index, std::move(r.point), std::move(r.state), std::move(r.job_id),
                         std::move(r.collected), std::move(r.reason)});
  }
  return data;
}

std::variant<SweepRecord, Problem> JobService::SweepToChange(const std::string& id,
                                                             const Principal& who) {
  auto sweep = store_.GetSweep(id, who.scope());
  if (!sweep) return MakeProblem(Code::kNotFound, "no sweep " + id);
  const auto owner = who.owner_restriction();
  if (owner && *owner != sweep->created_by) {
    return MakeProblem(Code::kForbidden, "sweep " + id + " was created by " + sweep->created_by +
                                             "; a writer may change only its own sweeps");
  }
  return *sweep;
}

std::variant<SweepRecord, Problem> JobService::CancelSweep(const std::string& id,
                                                           const Principal& who) {
  auto allowed = SweepToChange(id, who);
  if (std::holds_alternative<Problem>(allowed)) return allowed;
  const auto running = store_.CancelSweep(id);
  {
    std::lock_guard lock(mutex_);
    for (const auto& job_id : running) {
      if (auto it = running_.find(job_id); it != running_.end()) it->second->cancel = true;
    }
  }
  if (remote_) remote_->Wake();  // scancel within one poll
  return *store_.GetSweep(id, who.scope());
}

std::variant<SweepRecord, Problem> JobService::RetrySweep(const std::string& id,
                                                          const Principal& who) {
  auto allowed = SweepToChange(id, who);
  if (std::holds_alternative<Problem>(allowed)) return allowed;
  if (store_.RetrySweep(id) > 0) {
    SignalWork();
    if (remote_) remote_->Wake();
  }
  return *store_.GetSweep(id, who.scope());
}

std::variant<SweepRecord, Problem> JobService::ExtendSweep(const std::string& id, const json& body,
                                                           const Principal& who) {
  auto allowed = SweepToChange(id, who);
  if (auto* problem = std::get_if<Problem>(&allowed)) return *problem;
  const auto& record = std::get<SweepRecord>(allowed);
  const auto current = SweepDefinition::FromJson(json::parse(record.definition));
  auto parsed = jobs::ExtendSweep(current, body, kinds_, SweepLimits{options_.max_sweep_points});
  if (auto* problem = std::get_if<Problem>(&parsed)) return *problem;
  auto& prepared = std::get<PreparedSweep>(parsed);
  NewSweep more;
  more.definition = prepared.definition.ToJson().dump();
  more.engine_version = EngineVersion();
  more.points = prepared.definition.PointCount();
  more.timeout_s = std::min(prepared.timeout_s, options_.max_timeout_s);
  more.project = record.project;
  more.created_by = record.created_by;
  const std::vector<double> work = ChildWork(prepared);
  more.children = ToNewChildren(prepared, record.project);
  if (auto refused = AdmitSweepChildren(work, more.children, record.project)) return *refused;
  ListFilter first;  // new points run where the sweep's first ones did
  first.sweep = id;
  first.limit = 1;
  if (const auto rows = store_.List(first); !rows.empty()) more.executor = rows[0].executor;
  if (!store_.ExtendSweep(id, record.points, more)) {
    return MakeProblem(Code::kConflict,
                       "sweep " + id + " was extended meanwhile; read it and retry");
  }
  Signal(more.executor);
  return *store_.GetSweep(id, who.scope());
}

int JobService::SweepParallelism(const SweepDefinition& d) const {
  const int workers = std::max(1, static_cast<int>(workers_.size()));
  return d.max_parallel ? std::min(workers, *d.max_parallel) : workers;
}

std::optional<std::string> JobService::Collect(const JobRecord& job, const json& result) {
  if (!job.sweep_id) return std::nullopt;
  std::vector<std::pair<std::string, std::string>> columns;
  {
    std::lock_guard lock(collect_mutex_);
    auto it = collect_by_sweep_.find(*job.sweep_id);
    if (it != collect_by_sweep_.end()) columns = it->second;
  }
  if (columns.empty()) {
    const auto text = store_.SweepDefinitionText(*job.sweep_id);
    if (!text) return std::nullopt;
    columns = SweepDefinition::FromJson(json::parse(*text)).collect;
    std::lock_guard lock(collect_mutex_);
    if (collect_by_sweep_.size() > 1000) collect_by_sweep_.clear();  // a bound, not an LRU
    collect_by_sweep_[*job.sweep_id] = columns;
  }
  return CollectValues(result, columns).dump();
}

CancelOutcome JobService::Cancel(const std::string& id, const Principal& who) {
  const CancelOutcome outcome =
      store_.RequestCancel(id, who.scope(), who.owner_restriction(), who.user);
  if (outcome == CancelOutcome::kRequested) {
    std::lock_guard lock(mutex_);
    if (auto it = running_.find(id); it != running_.end()) it->second->cancel = true;
  }
  if (remote_ && outcome != CancelOutcome::kNotFound) remote_->Wake();
  return outcome;
}

// The live report a finished job keeps: the kind's last one (a heartbeat may have stored an older
// one), its phase "done" once the job succeeded; none when the kind never reported or the job goes
// back to the queue.
std::optional<std::string> JobService::FinalLive(Running& running, JobState state) {
  std::lock_guard lock(running.live_mutex);
  if (running.live.empty() || state == JobState::kQueued) return std::nullopt;
  if (state != JobState::kSucceeded) return running.live;
  json doc = json::parse(running.live);
  doc["phase"] = "done";
  return doc.dump();
}

JobService::Ended JobService::RunJob(const JobRecord& job, const std::shared_ptr<Running>& running,
                                     const std::function<void(double)>& while_running) {
  const auto start = std::chrono::steady_clock::now();
  const auto deadline =
      start + std::chrono::duration<double>(std::min(job.timeout_s, options_.max_timeout_s));
  bool timed_out = false;
  Ended ended;
  ended.project = job.project;
  ended.kind = job.kind;
  ended.finish.id = job.id;
  ended.finish.state = JobState::kFailed;
  const auto fail = [&](Problem p) {
    ended.finish.state = JobState::kFailed;
    ended.finish.error = p.ToJson().dump();
    ended.label = StateName(JobState::kFailed);
  };
  const JobKind* kind = kinds_.Find(job.kind);
  if (kind == nullptr) {
    Problem p = MakeProblem(Code::kInternal, "this server has no kind '" + job.kind + "'");
    p.reason = "error";
    fail(p);
  } else {
    RunContext context;
    context.mission_memo = &mission_memo_;
    const StoreResults stored(store_, job.project);
    context.stored_results = &stored;
    context.progress = [&](double fraction) {
      running->progress = std::clamp(fraction, 0.0, 1.0);
      if (while_running)
        while_running(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (std::chrono::steady_clock::now() > deadline) timed_out = true;
      return !(running->cancel || abort_running_ || timed_out);
    };
    context.report = [&](const std::string& phase, const json& live) {
      json doc = live.is_object() ? live : json::object();
      doc["phase"] = phase;
      std::lock_guard lock(running->live_mutex);
      running->live = doc.dump();
    };
    RunOutcome outcome = kind->Run(json::parse(job.spec), context);
    if (outcome.result) {
      ended.finish.state = JobState::kSucceeded;
      ended.label = StateName(JobState::kSucceeded);
      ended.finish.result = outcome.result->dump();
      if (ended.finish.result->size() > options_.max_result_bytes) {
        const Problem p = ResultTooLarge(ended.finish.result->size(), options_.max_result_bytes);
        ended.finish.result.reset();
        fail(p);
      } else {
        ended.finish.numbers = Store::NumbersOf(*outcome.result);
        try {
          ended.finish.collected = Collect(job, *outcome.result);
        } catch (const std::exception& e) {  // the result stands; its table row shows nulls
          std::fprintf(stderr, "cablessail: collecting sweep columns failed: %s\n", e.what());
        }
      }
    } else if (outcome.cancelled && running->cancel) {
      ended.finish.state = JobState::kCancelled;
      ended.label = StateName(JobState::kCancelled);
    } else if (outcome.cancelled && timed_out) {
      Problem p = MakeProblem(Code::kUnprocessable, "the job ran longer than its timeout of " +
                                                        std::to_string(job.timeout_s) + " s");
      p.title = "Job failed";
      p.reason = "timeout";
      fail(p);
    } else if (outcome.cancelled) {
      ended.finish.state = JobState::kQueued;  // server shutting down: back to the queue
      ended.label = "requeued";
    } else {
      fail(outcome.error);
    }
  }
  ended.finish.live = FinalLive(*running, ended.finish.state);
  ended.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return ended;
}

bool JobService::Heartbeats(const std::string& id, Running& r,
                            std::chrono::steady_clock::time_point now,
                            std::map<std::string, double>& progress,
                            std::map<std::string, std::string>& live) const {
  const double fraction = r.progress;
  progress[id] = fraction;
  std::lock_guard live_lock(r.live_mutex);
  if (!r.live.empty()) live[id] = r.live;
  if (fraction != r.synced_progress || (!r.live.empty() && r.live != r.synced_live)) return true;
  // Unchanged (a job claimed ahead, not started yet): its lease is written only once the next
  // heartbeat would come later than a quarter of the lease after the last write. With hundreds of
  // short jobs claimed ahead, renewing each twice a second was a row write per job per beat.
  const double due_s = std::max(0.0, options_.lease_s / 4 - options_.heartbeat_s);
  return now - r.lease_written >= std::chrono::duration<double>(due_s);
}

void JobService::HeartbeatLoop() {
  auto last_recovery = std::chrono::steady_clock::now();
  bool heartbeat_failing = false;
  for (;;) {
    std::map<std::string, double> progress;
    std::map<std::string, std::string> live;
    std::set<std::string> check_only;
    std::map<std::string, std::shared_ptr<Running>> written;  // whose lease this beat writes
    std::chrono::steady_clock::time_point now;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::duration<double>(options_.heartbeat_s), [this] {
        return abort_running_ || (!claiming_ && running_.empty() && claims_in_flight_ == 0);
      });
      // (a claim in flight may still register a job whose lease needs renewing)
      if (!claiming_ && running_.empty() && claims_in_flight_ == 0) return;
      now = std::chrono::steady_clock::now();
      for (const auto& [id, r] : running_) {
        if (Heartbeats(id, *r, now, progress, live)) {
          written[id] = r;
        } else {
          check_only.insert(id);
        }
      }
    }
    try {
      const auto cancel =
          store_.Heartbeat(options_.owner, progress, options_.lease_s, live, check_only);
      std::lock_guard lock(mutex_);
      for (const auto& [id, r] : written) {
        r->synced_progress = progress.at(id);
        if (const auto it = live.find(id); it != live.end()) r->synced_live = it->second;
        r->lease_written = now;
      }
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
