// The online backup of a database and the result artifacts its rows name.
#include <string>

#include "jobs/store/store.hpp"
#include "jobs/store/writer.hpp"

namespace cablessail::jobs {
namespace {

// The artifacts the copy's rows name, copied beside it (an older database has no column for them).
int CopyArtifacts(Connection& copy, const std::string& db_path, const std::string& to_path) {
  auto has_column =
      copy.Prepare("SELECT count(*) FROM pragma_table_info('results') WHERE name = 'artifact'");
  if (!has_column.Step() || has_column.Int(0) == 0) return 0;
  const ResultArtifacts from(ResultArtifacts::FolderFor(db_path));
  const ResultArtifacts to(ResultArtifacts::FolderFor(to_path));
  auto s = copy.Prepare(
      "SELECT artifact, artifact_bytes, artifact_sha256 FROM results WHERE artifact IS NOT NULL");
  int copied = 0;
  while (s.Step()) {
    const ArtifactRef ref{s.Text(0), s.Text(2), s.Int(1)};
    // Read and checked whole: a damaged file is not copied as if it were the result.
    const auto text = from.Read(ref);
    if (!text) {
      throw SqliteError("backup: result artifact " + from.folder() + "/" + ref.file +
                        " is missing or damaged (purged during the backup? run it again)");
    }
    to.WriteAs(ref, *text);
    ++copied;
  }
  return copied;
}

}  // namespace

int BackupDatabase(const std::string& db_path, const std::string& to_path) {
  Connection source(db_path, true);
  CreatePrivateFile(to_path);
  Connection target(to_path, false);
  sqlite3_backup* backup = sqlite3_backup_init(target.raw(), "main", source.raw(), "main");
  if (backup == nullptr) throw SqliteError("backup: " + std::string(sqlite3_errmsg(target.raw())));
  int rc = SQLITE_OK;
  // A few hundred pages per step, so a server writing meanwhile is held up only briefly; a write
  // during the copy makes SQLite restart it, which the loop absorbs.
  do {
    rc = sqlite3_backup_step(backup, 256);
    if (rc == SQLITE_BUSY || rc == SQLITE_LOCKED) sqlite3_sleep(20);
  } while (rc == SQLITE_OK || rc == SQLITE_BUSY || rc == SQLITE_LOCKED);
  sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) {
    throw SqliteError("backup: " + std::string(sqlite3_errstr(rc)), rc & 0xff);
  }
  // The copy is a plain rollback-journal file until a server opens it (which turns WAL back on).
  target.Exec("PRAGMA journal_mode=DELETE");
  return CopyArtifacts(target, db_path, to_path);
}

}  // namespace cablessail::jobs
