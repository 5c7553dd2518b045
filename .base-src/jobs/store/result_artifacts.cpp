#include "jobs/store/result_artifacts.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "jobs/core/canonical.hpp"
#include "jobs/store/atomic_file.hpp"
#include "jobs/store/sqlite.hpp"

namespace cablessail::jobs {
namespace {

// A name no earlier attempt of the job can have used: a requeued job's rerun, or a finish retried
// by another worker after a lost lease, never overwrites a file a committed row names.
std::string NewArtifactName(const std::string& job_id) {
  thread_local std::mt19937_64 rng{std::random_device{}()};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string name = job_id + ".";
  const std::uint64_t r = rng();
  for (int i = 0; i < 16; ++i) name.push_back(kHex[(r >> (4 * i)) & 15]);
  return name + ".json";
}

bool IsArtifactName(const std::string& name) {
  return name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0;
}

}  // namespace

std::string ResultArtifacts::FolderFor(const std::string& db_path) {
  if (db_path.empty() || db_path == ":memory:") return "";
  return db_path + ".results";
}

ArtifactRef ResultArtifacts::Write(const std::string& job_id, std::string_view text) const {
  ArtifactRef ref{NewArtifactName(job_id), Sha256Hex(text), static_cast<std::int64_t>(text.size())};
  WriteAs(ref, text);
  return ref;
}

void ResultArtifacts::WriteAs(const ArtifactRef& ref, std::string_view text) const {
  if (!enabled()) throw SqliteError("result artifacts are disabled for an in-memory database");
  // 0700: results are readable by the service's user only, as the database file is (0600).
  if (mkdir(folder_.c_str(), 0700) != 0 && errno != EEXIST) {
    throw SqliteError("cannot create " + folder_, errno == ENOSPC ? SQLITE_FULL : SQLITE_IOERR);
  }
  try {
    WriteFileAtomically(PathOf(ref), text, 0600);
  } catch (const FileWriteError& e) {
    const bool full = e.error_number == ENOSPC || e.error_number == EDQUOT;
    throw SqliteError(std::string("result artifact: ") + e.what(),
                      full ? SQLITE_FULL : SQLITE_IOERR);
  }
}

std::optional<std::string> ResultArtifacts::Read(const ArtifactRef& ref) const {
  std::ifstream in(PathOf(ref), std::ios::binary);
  if (!in) return std::nullopt;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (static_cast<std::int64_t>(text.size()) != ref.bytes || Sha256Hex(text) != ref.sha256) {
    return std::nullopt;
  }
  return text;
}

void ResultArtifacts::Touch(const std::string& file) const {
  if (enabled() && !file.empty()) utimensat(AT_FDCWD, (folder_ + "/" + file).c_str(), nullptr, 0);
}

void ResultArtifacts::Remove(const std::string& file) const {
  if (enabled() && !file.empty()) unlink((folder_ + "/" + file).c_str());
}

int ResultArtifacts::RemoveUnreferenced(const std::set<std::string>& referenced,
                                        double min_age_s) const {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!enabled() || !fs::is_directory(folder_, ec)) return 0;
  const auto cutoff =
      fs::file_time_type::clock::now() - std::chrono::duration_cast<fs::file_time_type::duration>(
                                             std::chrono::duration<double>(min_age_s));
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(folder_, ec)) {
    const std::string name = entry.path().filename().string();
    // Temporary files of interrupted writes end ".tmp.<pid>"; artifacts end ".json".
    const bool temporary = name.find(".tmp.") != std::string::npos;
    if (!temporary && (!IsArtifactName(name) || referenced.count(name) > 0)) continue;
    if (entry.last_write_time(ec) > cutoff || ec) continue;
    if (fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace cablessail::jobs
