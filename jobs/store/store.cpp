// The Store facade: each call runs its part's SQL on the connection it needs — a reader, or the
// writer with the durability it needs — and keeps what lives beside the database (result
// artifacts) in step with what commits.
#include "jobs/store/store.hpp"

#include <sys/stat.h>
#include <sys/statvfs.h>

#include <cstdio>
#include <set>

#include <nlohmann/json.hpp>

#include "jobs/store/checkpointer.hpp"
#include "jobs/store/edits.hpp"
#include "jobs/store/migrations.hpp"
#include "jobs/store/queue.hpp"
#include "jobs/store/reader_pool.hpp"
#include "jobs/store/search.hpp"
#include "jobs/store/store_rows.hpp"
#include "jobs/store/tokens.hpp"
#include "jobs/store/writer.hpp"

namespace cablessail::jobs {

Store::Store(std::string path, StoreOptions options)
    : path_(std::move(path)), options_(options), artifacts_(ResultArtifacts::FolderFor(path_)) {
  writer_ = std::make_unique<Writer>(path_, options_);
  schema_version_ = Migrate(writer_->db());
  checkpointer_ = std::make_unique<Checkpointer>(path_, options_, writer_->counters());
  writer_->OnWalFrames(
      [checkpointer = checkpointer_.get()](int frames) { checkpointer->Nudge(frames); });
  readers_ =
      std::make_unique<ReaderPool>(path_, options_.read_connections, options_.reader_mmap_bytes);
  RemoveOrphanArtifacts();
  writer_->Start();
  checkpointer_->Start();
}

Store::~Store() {
  writer_->Stop();  // commits what is queued
  checkpointer_->Stop();
  checkpointer_->Truncate();
}

Store::Reader::Reader(ReaderPool& pool) : pool_(pool), db_(pool.Take()) {}
Store::Reader::~Reader() { pool_.GiveBack(std::move(db_)); }

void Store::Write(const std::function<void(Connection&)>& op) { writer_->Write(op); }

int Store::LatestSchemaVersion() { return LatestMigration(); }

void Store::RemoveOrphanArtifacts() {
  if (!artifacts_.enabled()) return;
  std::set<std::string> referenced;
  auto s = writer_->db().Prepare("SELECT artifact FROM results WHERE artifact IS NOT NULL");
  while (s.Step()) referenced.insert(s.Text(0));
  // Written by a worker that crashed before its finish committed. Ten minutes: another process
  // sharing this database may be between writing a file and committing the row that names it.
  const int removed = artifacts_.RemoveUnreferenced(referenced, 600.0);
  if (removed > 0) {
    std::fprintf(stderr, "cablessail: removed %d result artifact(s) no job names\n", removed);
  }
}

StoreStats Store::Stats() const {
  StoreStats stats;
  struct stat st {};
  if (::stat((path_ + "-wal").c_str(), &st) == 0) stats.wal_bytes = st.st_size;
  const WalCounters& c = writer_->counters();
  stats.passive_checkpoints = c.passive_checkpoints;
  stats.truncate_checkpoints = c.truncate_checkpoints;
  stats.full_commits = c.full_commits;
  stats.normal_commits = c.normal_commits;
  stats.disk_full = disk_full();
  return stats;
}

bool Store::disk_full() const {
  auto& full = writer_->counters().disk_full;
  if (!full || path_.empty() || path_ == ":memory:") return full;
  // Space came back without a durable write since (an idle server, an operator who cleaned up).
  const auto slash = path_.rfind('/');
  const std::string folder = slash == std::string::npos ? "." : path_.substr(0, slash + 1);
  struct statvfs fs {};
  if (statvfs(folder.c_str(), &fs) == 0 &&
      static_cast<std::int64_t>(fs.f_bavail) * static_cast<std::int64_t>(fs.f_frsize) >=
          options_.disk_free_bytes) {
    full = false;
  }
  return full;
}

// --- jobs: submit, read, edit, purge

InsertOutcome Store::Insert(const NewJob& job) {
  InsertOutcome outcome{InsertOutcome::Status::kCreated, {}};
  Write([&](Connection& db) { outcome = InsertJobIn(db, job); });
  return outcome;
}

std::optional<JobRecord> Store::Get(const std::string& id, const Scope& scope) {
  return Read([&](Connection& db) { return SelectJob(db, id, scope); });
}

std::vector<JobRecord> Store::List(const ListFilter& filter) {
  return Read([&](Connection& db) { return ListJobsIn(db, filter); });
}

std::optional<StoredResult> Store::GetStoredResult(const std::string& id, const Scope& scope) {
  return Read([&](Connection& db) { return SelectStoredResult(db, id, scope); });
}

std::optional<std::string> Store::GetResult(const std::string& id, const Scope& scope) {
  auto stored = GetStoredResult(id, scope);
  if (!stored) return std::nullopt;
  return ResultText(std::move(*stored));
}

std::string Store::ResultText(StoredResult stored) const {
  if (!stored.artifact) return std::move(stored.text);
  auto text = artifacts_.Read(*stored.artifact);
  if (!text) {
    throw SqliteError("result artifact " + artifacts_.folder() + "/" + stored.artifact->file +
                          " is missing or does not match its stored size and SHA-256",
                      SQLITE_CORRUPT);
  }
  return std::move(*text);
}

std::map<std::string, std::int64_t> Store::CountByState(const Scope& scope) {
  return Read([&](Connection& db) { return CountByStateIn(db, scope); });
}

PatchOutcome Store::Update(const std::string& id, const Scope& scope, const JobPatch& patch,
                           std::optional<std::int64_t> if_version,
                           const std::optional<std::string>& owner, const std::string& actor) {
  PatchOutcome out{PatchOutcome::Status::kNotFound, std::nullopt};
  Write([&](Connection& db) { out = UpdateJobIn(db, id, scope, patch, if_version, owner, actor); });
  return out;
}

std::vector<std::string> Store::Purge(const PurgeOptions& o) {
  std::vector<std::string> ids, artifact_files;
  Write([&](Connection& db) { PurgeIn(db, o, ids, artifact_files); });
  // After the commit: a crash before this leaves files no row names, removed at the next start.
  for (const auto& file : artifact_files) artifacts_.Remove(file);
  return ids;
}

// --- tokens and audit

void Store::CreateToken(const TokenRecord& t, const std::string& actor) {
  Write([&](Connection& db) { CreateTokenIn(db, t, actor); });
}

std::vector<TokenRecord> Store::ListTokens(const Scope& scope) {
  return Read([&](Connection& db) { return ListTokensIn(db, scope); });
}

bool Store::RevokeToken(const std::string& id, const Scope& scope, const std::string& actor) {
  bool revoked = false;
  Write([&](Connection& db) { revoked = RevokeTokenIn(db, id, scope, actor); });
  return revoked;
}

std::optional<TokenRecord> Store::FindToken(const std::string& hash) {
  return Read([&](Connection& db) { return FindTokenIn(db, hash); });
}

void Store::Audit(const AuditEntry& entry) {
  Write([&](Connection& db) { AuditIn(db, entry); });
}

std::vector<AuditEntry> Store::ListAudit(const Scope& scope, int limit,
                                         std::optional<std::int64_t> before_seq) {
  return Read([&](Connection& db) { return ListAuditIn(db, scope, limit, before_seq); });
}

// --- the queue: a worker's writes are recoverable (README "Design": group commit)

std::optional<JobRecord> Store::ClaimNext(const std::string& owner, double lease_s) {
  std::optional<JobRecord> claimed;
  writer_->Write([&](Connection& db) { claimed = ClaimIn(db, owner, lease_s); },
                 Durability::kRecoverable);
  return claimed;
}

std::vector<std::string> Store::Heartbeat(const std::string& owner,
                                          const std::map<std::string, double>& progress,
                                          double lease_s,
                                          const std::map<std::string, std::string>& live,
                                          const std::set<std::string>& check_only) {
  std::vector<std::string> cancel;
  if (progress.empty()) return cancel;
  writer_->Write(
      [&](Connection& db) { cancel = HeartbeatIn(db, owner, progress, lease_s, live, check_only); },
      Durability::kRecoverable);
  return cancel;
}

Store::FinishOutcome Store::FinishAndClaim(Finish* finish, const std::string& owner, double lease_s,
                                           bool claim) {
  return FinishAndClaimAsync(finish, owner, lease_s, claim ? 1 : 0).Get();
}

Store::PendingBatch Store::FinishAndClaimBatchAsync(
    std::vector<Finish*> finishes, const std::string& owner, double lease_s, int max_claims,
    int min_claimable, std::function<void(const JobRecord&)> on_claim) {
  for (Finish* f : finishes) StageResult(*f);
  PendingBatch pending;
  pending.store_ = this;
  pending.finishes_ = finishes;
  pending.out_ = std::make_shared<BatchOutcome>();
  const int claims = min_claimable > 0 ? max_claims : 0;
  pending.done_ = writer_->Submit(
      [finishes = std::move(finishes), owner, lease_s, claims, min_claimable,
       on_claim = std::move(on_claim), out = pending.out_](Connection& db) {
        out->finished.assign(finishes.size(), false);
        for (size_t i = 0; i < finishes.size(); ++i) {
          out->finished[i] = FinishIn(db, *finishes[i], owner);
        }
        if (claims > 0) {
          out->next = ClaimBatchIn(db, owner, lease_s, claims, min_claimable, on_claim);
        }
      },
      Durability::kRecoverable);
  return pending;
}

Store::BatchOutcome Store::PendingBatch::Get() {
  done_.get();  // rethrows the write's error (the staged artifacts stay for the retry)
  for (size_t i = 0; i < finishes_.size(); ++i) {
    if (!out_->finished[i]) store_->DiscardStaged(*finishes_[i]);
  }
  return std::move(*out_);
}

Store::PendingFinish Store::FinishAndClaimAsync(Finish* finish, const std::string& owner,
                                                double lease_s, int min_claimable,
                                                std::function<void(const JobRecord&)> on_claim) {
  PendingFinish pending;
  pending.has_finish_ = finish != nullptr;
  pending.batch_ =
      FinishAndClaimBatchAsync(finish ? std::vector<Finish*>{finish} : std::vector<Finish*>{},
                               owner, lease_s, 1, min_claimable, std::move(on_claim));
  return pending;
}

Store::FinishOutcome Store::PendingFinish::Get() {
  BatchOutcome batch = batch_.Get();
  FinishOutcome out;
  out.finished = has_finish_ && batch.finished.at(0);
  if (!batch.next.empty()) out.next = std::move(batch.next.front());
  return out;
}

std::optional<JobRecord> Store::PendingFinish::claimed() const {
  if (batch_.claimed().empty()) return std::nullopt;
  return batch_.claimed().front();
}

void Store::StageResult(Finish& f) {
  if (f.artifact) return artifacts_.Touch(f.artifact->file);  // a retry: written already
  if (!f.result || f.result->size() <= options_.result_inline_bytes || !artifacts_.enabled()) {
    return;
  }
  if (!f.numbers) f.numbers = NumbersOf(nlohmann::json::parse(*f.result));
  try {
    f.artifact = artifacts_.Write(f.id, *f.result);
  } catch (const SqliteError& e) {
    // /healthz says so until a write succeeds again
    if (e.disk_full()) writer_->counters().disk_full = true;
    throw;
  }
  f.result.reset();
}

void Store::DiscardStaged(const Finish& f) {
  if (f.artifact) artifacts_.Remove(f.artifact->file);
}

Store::ResultNumbers Store::NumbersOf(const nlohmann::json& result) {
  return ResultNumbersOf(result);
}

namespace {

Store::Finish Ending(const std::string& id, JobState state) {
  Store::Finish f;
  f.id = id;
  f.state = state;
  return f;
}

}  // namespace

bool Store::Complete(const std::string& id, const std::string& owner, const std::string& result) {
  Finish f = Ending(id, JobState::kSucceeded);
  f.result = result;
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::Fail(const std::string& id, const std::string& owner, const std::string& problem) {
  Finish f = Ending(id, JobState::kFailed);
  f.error = problem;
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::FinishCancelled(const std::string& id, const std::string& owner) {
  Finish f = Ending(id, JobState::kCancelled);
  return FinishAndClaim(&f, owner, 0, false).finished;
}

bool Store::Requeue(const std::string& id, const std::string& owner) {
  Finish f = Ending(id, JobState::kQueued);
  return FinishAndClaim(&f, owner, 0, false).finished;
}

CancelOutcome Store::RequestCancel(const std::string& id, const Scope& scope,
                                   const std::optional<std::string>& owner,
                                   const std::string& actor) {
  CancelOutcome outcome = CancelOutcome::kNotFound;
  Write([&](Connection& db) { outcome = RequestCancelIn(db, id, scope, owner, actor); });
  return outcome;
}

std::pair<int, int> Store::RecoverExpired(int max_attempts) {
  std::pair<int, int> counts{0, 0};
  Write([&](Connection& db) { counts = RecoverExpiredIn(db, max_attempts); });
  return counts;
}

}  // namespace cablessail::jobs
