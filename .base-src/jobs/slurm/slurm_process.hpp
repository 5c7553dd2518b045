// Runs a command (sbatch, squeue, scancel, ...) as an argv vector — no shell, so no string a user
// sent can become shell syntax — with a time limit, capturing stdout and stderr.
#pragma once

#include <string>
#include <vector>

namespace cablessail::jobs {

struct ProcessResult {
  int exit_code = -1;  // -1: could not start, or killed (see timed_out)
  bool timed_out = false;
  std::string out, err;
  bool ok() const { return exit_code == 0 && !timed_out; }
};

// argv[0] is looked up in PATH. The child is killed (SIGKILL, its process group) after
// `timeout_s`; its stdin is /dev/null.
ProcessResult RunProcess(const std::vector<std::string>& argv, double timeout_s);

}  // namespace cablessail::jobs
