#include "jobs/store/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace cablessail::jobs {
namespace {

[[noreturn]] void ThrowFileError(const std::string& what, const std::string& path,
                                 int error_number) {
  throw FileWriteError(what + " " + path + ": " + std::strerror(error_number), error_number);
}

void WriteAllBytes(int fd, std::string_view bytes, const std::string& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) ThrowFileError("cannot write", path, errno);
    done += static_cast<size_t>(n);
  }
}

void FsyncFolder(const std::string& folder) {
  const int fd = open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    fsync(fd);
    close(fd);
  }
}

}  // namespace

void WriteFileAtomically(const std::string& path, std::string_view bytes, unsigned mode) {
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) ThrowFileError("cannot create", tmp, errno);
  try {
    WriteAllBytes(fd, bytes, tmp);
    if (fsync(fd) != 0) ThrowFileError("cannot sync", tmp, errno);
  } catch (...) {
    close(fd);
    unlink(tmp.c_str());
    throw;
  }
  close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error_number = errno;
    unlink(tmp.c_str());
    ThrowFileError("cannot rename", tmp, error_number);
  }
  FsyncFolder(std::filesystem::path(path).parent_path().string());
}

}  // namespace cablessail::jobs
