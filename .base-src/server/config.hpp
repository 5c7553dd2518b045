// Server configuration: defaults, then an optional JSON config file (--config), then flags.
#pragma once

#include <string>
#include <vector>

#include "api/http_api.hpp"
#include "jobs/queue/service.hpp"
#include "jobs/slurm/slurm_executor.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::server {

struct Config {
  std::string db_path = "cablessail.db";
  std::string host = "127.0.0.1";
  int port = 8080;
  double shutdown_grace_s = 10.0;
  jobs::StoreOptions store;
  jobs::ServiceOptions service;
  api::ApiOptions api;
  std::string executor = "local";  // local | slurm (then `slurm` and `routing` apply)
  jobs::SlurmOptions slurm;
  jobs::ExecutorRouting routing;
};

// Parses `serve` arguments. Returns an error message, empty on success.
std::string ParseServeArgs(const std::vector<std::string>& args, Config& config);
std::string ServeUsage();
// 127.0.0.0/8, ::1 and localhost: the only addresses --auth off may bind.
bool IsLoopback(const std::string& host);

}  // namespace cablessail::server
