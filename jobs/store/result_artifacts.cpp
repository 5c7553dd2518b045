#include "jobs/store/result_artifacts.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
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

bool AllOf(const std::string& s, size_t from, size_t count, const char* alphabet) {
  if (s.size() < from + count) return false;
  return s.find_first_not_of(alphabet, from) >= from + count;
}

}  // namespace

bool ResultArtifacts::IsServerMadeName(const std::string& file) {
  // NewId: a prefix letter, 10 time and 16 random characters of Crockford base32 (jobs/store/ids).
  static constexpr char kIdAlphabet[] = "0123456789abcdefghjkmnpqrstvwxyz";
  static constexpr size_t kId = 27, kRandom = 16;
  return file.size() == kId + 1 + kRandom + 5 && file[0] >= 'a' && file[0] <= 'z' &&
         AllOf(file, 1, kId - 1, kIdAlphabet) && file[kId] == '.' &&
         AllOf(file, kId + 1, kRandom, "0123456789abcdef") &&
         file.compare(kId + 1 + kRandom, 5, ".json") == 0;
}

std::optional<std::string> ResultArtifacts::PathOf(const ArtifactRef& ref) const {
  if (!enabled()) return std::nullopt;
  if (IsServerMadeName(ref.file)) return folder_ + "/" + ref.file;
  // Only a database changed outside the server names such a file (a crafted backup restored).
  std::fprintf(stderr,
               "cablessail: integrity error: the database names result artifact \"%s\", not a "
               "name this server makes; refused (nothing outside %s/ is read or removed)\n",
               ref.file.c_str(), folder_.c_str());
  return std::nullopt;
}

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
  const auto path = PathOf(ref);
  if (!path) throw SqliteError("result artifact name \"" + ref.file + "\" refused", SQLITE_CORRUPT);
  if (mkdir(folder_.c_str(), 0700) != 0 && errno != EEXIST) {
    throw SqliteError("cannot create " + folder_, errno == ENOSPC ? SQLITE_FULL : SQLITE_IOERR);
  }
  try {
    WriteFileAtomically(*path, text, 0600);
  } catch (const FileWriteError& e) {
    const bool full = e.error_number == ENOSPC || e.error_number == EDQUOT;
    throw SqliteError(std::string("result artifact: ") + e.what(),
                      full ? SQLITE_FULL : SQLITE_IOERR);
  }
}

std::optional<std::string> ResultArtifacts::Read(const ArtifactRef& ref) const {
  const auto path = PathOf(ref);
  if (!path) return std::nullopt;
  std::ifstream in(*path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (static_cast<std::int64_t>(text.size()) != ref.bytes || Sha256Hex(text) != ref.sha256) {
    return std::nullopt;
  }
  return text;
}

void ResultArtifacts::Touch(const std::string& file) const {
  if (file.empty()) return;
  if (const auto path = PathOf({file, "", 0})) utimensat(AT_FDCWD, path->c_str(), nullptr, 0);
}

void ResultArtifacts::Remove(const std::string& file) const {
  if (file.empty()) return;
  if (const auto path = PathOf({file, "", 0})) unlink(path->c_str());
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
