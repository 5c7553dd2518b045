// Result artifacts: results too large to keep inline in SQLite live as files beside the database,
// in `<db>.results/`. A large result in a row costs its size twice in the WAL and again at each
// checkpoint, and SQLite caps a value at 1 GB; a file is written once and streamed on GET.
//
// The file is written (write, fsync, rename, fsync the folder) before the commit that names it,
// so a committed row always has its file; a crash in between leaves an unnamed file, which the
// store removes when it next opens. Files are immutable; the row that names one holds its size and
// SHA-256 (the result's ETag). Read() checks both; a GET streams the file checking its size only
// (hashing tens of megabytes per GET would cost more than sending them).
#pragma once

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>

namespace cablessail::jobs {

struct ArtifactRef {
  std::string file;    // a name inside the artifact folder (no directories)
  std::string sha256;  // of the file's bytes, 64 lowercase hex digits
  std::int64_t bytes = 0;
};

class ResultArtifacts {
 public:
  // `folder` empty: artifacts are disabled (an in-memory database); Write then throws.
  explicit ResultArtifacts(std::string folder) : folder_(std::move(folder)) {}
  // The folder that holds the artifacts of the database at `db_path` ("" for ":memory:").
  static std::string FolderFor(const std::string& db_path);

  bool enabled() const { return !folder_.empty(); }
  const std::string& folder() const { return folder_; }
  std::string PathOf(const ArtifactRef& ref) const { return folder_ + "/" + ref.file; }

  // Writes `text` as a new artifact of job `job_id`, durably. Throws SqliteError: artifacts are
  // part of the store, so a full disk (SQLITE_FULL) or another I/O error (SQLITE_IOERR) is
  // reported, and retried by the workers, as the store's own write errors are.
  ArtifactRef Write(const std::string& job_id, std::string_view text) const;
  // Writes `text` under the name `ref` already has (a backup's copy). Throws as Write does.
  void WriteAs(const ArtifactRef& ref, std::string_view text) const;
  // The artifact's bytes; nullopt when the file is missing or its size or hash differ from the
  // row's (never a damaged result passed on as if it were the computed one).
  std::optional<std::string> Read(const ArtifactRef& ref) const;
  // Marks a staged artifact as recent, so no store opening meanwhile takes it for an orphan while
  // its finish is being retried (a full disk can last longer than the orphans' age limit).
  void Touch(const std::string& file) const;
  // Removes an artifact (its row is gone or was never committed); a missing file is not an error.
  void Remove(const std::string& file) const;
  // Removes files not in `referenced` that are older than `min_age_s` (a younger one may belong
  // to a finish another process has not committed yet). Returns how many were removed.
  int RemoveUnreferenced(const std::set<std::string>& referenced, double min_age_s) const;

 private:
  std::string folder_;
};

}  // namespace cablessail::jobs
