#include "api/result_stream.hpp"

#include <fcntl.h>
#include <httplib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <memory>
#include <vector>

namespace cablessail::api {
namespace {

constexpr size_t kArtifactSliceBytes = 256 * 1024;

struct ArtifactFd {
  int fd = -1;
  ~ArtifactFd() {
    if (fd >= 0) close(fd);
  }
};

}  // namespace

bool StreamArtifact(const jobs::ResultArtifacts& artifacts, const jobs::ArtifactRef& ref,
                    httplib::Response& res) {
  const auto path = artifacts.PathOf(ref);
  if (!path) return false;
  auto file = std::make_shared<ArtifactFd>();
  file->fd = open(path->c_str(), O_RDONLY | O_CLOEXEC);
  struct stat info {};
  if (file->fd < 0 || fstat(file->fd, &info) != 0 || info.st_size != ref.bytes) return false;
  res.status = 200;
  res.set_content_provider(static_cast<size_t>(ref.bytes), "application/json",
                           [file](size_t offset, size_t length, httplib::DataSink& sink) {
                             std::vector<char> slice(std::min(length, kArtifactSliceBytes));
                             ssize_t n = -1;
                             do {
                               n = pread(file->fd, slice.data(), slice.size(),
                                         static_cast<off_t>(offset));
                             } while (n < 0 && errno == EINTR);
                             // A short file (it cannot shrink: artifacts are immutable) ends the
                             // response early; the client sees fewer bytes than Content-Length,
                             // never other bytes.
                             if (n <= 0) return false;
                             return sink.write(slice.data(), static_cast<size_t>(n));
                           });
  return true;
}

}  // namespace cablessail::api
