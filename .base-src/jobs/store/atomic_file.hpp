// Durable whole-file writes: a reader (or a restart after a crash) sees the old file, no file, or
// the whole new one, never a part.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace cablessail::jobs {

// A failed file write; `error_number` is the errno (ENOSPC: the disk is full).
struct FileWriteError : std::runtime_error {
  FileWriteError(const std::string& what, int error_number)
      : std::runtime_error(what), error_number(error_number) {}
  int error_number;
};

// Writes `bytes` to `path` through `<path>.tmp.<pid>`: write, fsync, rename, fsync the folder.
// The file is created with `mode`. Throws FileWriteError (the temporary file removed).
void WriteFileAtomically(const std::string& path, std::string_view bytes, unsigned mode = 0644);

}  // namespace cablessail::jobs
