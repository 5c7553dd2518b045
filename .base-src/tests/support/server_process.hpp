// Starts the real `cablessail serve` binary on a free port with a given SQLite file, for API tests
// that talk HTTP to it, restart it, or kill -9 it.
#pragma once

#include <httplib.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace cablessail::testing {

class ServerProcess {
 public:
  // stderr_path: where the server's stderr goes (inherited when empty).
  ServerProcess(const std::string& db_path, std::vector<std::string> extra_args = {},
                const std::string& stderr_path = "") {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      if (!stderr_path.empty()) {
        FILE* err = fopen(stderr_path.c_str(), "w");
        if (err) dup2(fileno(err), STDERR_FILENO);
      }
      close(out[0]);
      close(out[1]);
      std::vector<std::string> args = {CABLESSAIL_BINARY, "serve", "--db", db_path, "--port", "0"};
      args.insert(args.end(), extra_args.begin(), extra_args.end());
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    // The first stdout line is "cablessail V listening on http://HOST:PORT (...)".
    FILE* f = fdopen(out[0], "r");
    char line[512] = {};
    if (!fgets(line, sizeof line, f)) {
      fclose(f);
      Reap();
      throw std::runtime_error("server did not start");
    }
    const std::string text = line;
    const auto colon = text.find(':', text.find("://") + 3);
    port_ = std::stoi(text.substr(colon + 1));
    first_line_ = text;
    stdout_ = f;
  }
  ~ServerProcess() {
    if (pid_ > 0) Kill();
    if (stdout_) fclose(stdout_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  const std::string& first_line() const { return first_line_; }
  pid_t pid() const { return pid_; }
  httplib::Client Client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(30, 0);
    return c;
  }
  // SIGTERM and wait; returns the exit status.
  int Stop() { return Signal(SIGTERM); }
  int Kill() { return Signal(SIGKILL); }

 private:
  int Signal(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    return Reap();
  }
  int Reap() {
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  pid_t pid_ = -1;
  int port_ = 0;
  std::string first_line_;
  FILE* stdout_ = nullptr;
};

}  // namespace cablessail::testing
