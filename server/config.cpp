#include "server/config.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cablessail::server {
namespace {

using Setter = std::function<void(Config&, const std::string&)>;

int ToInt(const std::string& v) {
  size_t used = 0;
  const int out = std::stoi(v, &used);
  if (used != v.size()) throw std::invalid_argument(v);
  return out;
}
double ToDouble(const std::string& v) {
  size_t used = 0;
  const double out = std::stod(v, &used);
  if (used != v.size()) throw std::invalid_argument(v);
  return out;
}

using OptionTable = std::map<std::string, std::pair<Setter, std::string>>;

// The database, the workers and their limits.
OptionTable ServiceOptions() {
  return {
      {"db",
       {[](Config& c, const std::string& v) { c.db_path = v; }, "SQLite file (cablessail.db)"}},
      {"host", {[](Config& c, const std::string& v) { c.host = v; }, "bind address (127.0.0.1)"}},
      {"port",
       {[](Config& c, const std::string& v) { c.port = ToInt(v); }, "port, 0 = any free (8080)"}},
      {"workers",
       {[](Config& c, const std::string& v) { c.service.workers = ToInt(v); },
        "worker threads; -1 = one per hardware thread, 0 = accept only (-1)"}},
      {"lease-s",
       {[](Config& c, const std::string& v) { c.service.lease_s = ToDouble(v); },
        "job lease; a crashed worker's job is retried after it (10)"}},
      {"max-sweep-points",
       {[](Config& c, const std::string& v) { c.service.max_sweep_points = ToInt(v); },
        "most points one sweep may have (100000)"}},
      {"max-sweep-work",
       {[](Config& c, const std::string& v) { c.service.max_sweep_work = ToDouble(v); },
        "most work one sweep may ask for, in per-job work budgets (300)"}},
      {"max-queued-children",
       {[](Config& c, const std::string& v) { c.service.max_queued_children = ToInt(v); },
        "sweep children one project may have queued; more is a 429 (100000)"}},
      {"max-search-evaluations",
       {[](Config& c, const std::string& v) { c.service.work.max_search_evaluations = ToInt(v); },
        "kind runs one design_search may ask for, max_evaluations x evaluations (2000)"}},
      {"max-attempts",
       {[](Config& c, const std::string& v) { c.service.max_attempts = ToInt(v); },
        "lost workers before a job fails as worker_lost (3)"}},
      {"max-timeout-s",
       {[](Config& c, const std::string& v) { c.service.max_timeout_s = ToDouble(v); },
        "cap on every kind's timeout (3600)"}},
      {"max-body-bytes",
       {[](Config& c, const std::string& v) {
          c.api.max_body_bytes = static_cast<size_t>(ToDouble(v));
        },
        "largest request body (1048576)"}},
      {"max-result-bytes",
       {[](Config& c, const std::string& v) {
          c.service.max_result_bytes = static_cast<size_t>(ToDouble(v));
        },
        "largest stored result; a bigger one fails its job as result_too_large (67108864)"}},
      {"result-inline-bytes",
       {[](Config& c, const std::string& v) {
          c.store.result_inline_bytes = static_cast<size_t>(ToDouble(v));
        },
        "results larger than this are kept in files in <db>.results/, not in the database "
        "(1048576)"}},
      {"shutdown-grace-s",
       {[](Config& c, const std::string& v) { c.shutdown_grace_s = ToDouble(v); },
        "on SIGTERM, how long running jobs may finish before they are requeued (10)"}},
      {"synchronous",
       {[](Config& c, const std::string& v) {
          if (v != "full" && v != "normal") throw std::invalid_argument(v);
          c.store.synchronous = v;
        },
        "full (survives power loss) or normal (survives a process crash) (full)"}},
  };
}

// The HTTP server: connections, authentication, rate, TLS, the dashboard.
OptionTable HttpOptions() {
  return {
      {"listen-backlog",
       {[](Config& c, const std::string& v) { c.api.listen_backlog = ToInt(v); },
        "connections queued by the kernel before accept (1024)"}},
      {"read-timeout-s",
       {[](Config& c, const std::string& v) { c.api.read_timeout_s = ToInt(v); },
        "longest pause between two reads of a request (5)"}},
      {"keep-alive-s",
       {[](Config& c, const std::string& v) { c.api.keep_alive_timeout_s = ToInt(v); },
        "idle keep-alive connections are closed after this (5)"}},
      {"head-timeout-s",
       {[](Config& c, const std::string& v) { c.api.head_timeout_s = ToDouble(v); },
        "a request line and its headers must arrive within this, and a TLS handshake before them "
        "(10)"}},
      {"max-pending-heads",
       {[](Config& c, const std::string& v) {
          const int heads = ToInt(v);
          if (heads < 1) throw std::invalid_argument(v);
          c.api.max_pending_heads = static_cast<size_t>(heads);
        },
        "connections waiting for or sending a request head; past this the oldest are closed "
        "(1024)"}},
      {"http-threads",
       {[](Config& c, const std::string& v) { c.api.http_threads = ToInt(v); },
        "connections served at once, a thread each, started on demand (4096)"}},
      {"auth",
       {[](Config& c, const std::string& v) {
          if (v != "required" && v != "off") throw std::invalid_argument(v);
          c.api.auth_required = v == "required";
        },
        "required (Authorization: Bearer <token> on every route but /healthz) or off (only on "
        "loopback) (off)"}},
      {"auth-cache-s",
       {[](Config& c, const std::string& v) { c.api.auth_cache_s = ToDouble(v); },
        "a verified token is re-read from the database after this long; a revocation takes "
        "effect within it (1)"}},
      {"metrics-open",
       {[](Config& c, const std::string& v) {
          if (v != "true" && v != "false") throw std::invalid_argument(v);
          c.api.metrics_open = v == "true";
        },
        "with --auth required: serve /metrics without a token (false)"}},
      {"allowed-hosts",
       {[](Config& c, const std::string& v) {
          c.api.allowed_hosts.clear();
          std::stringstream list(v);
          for (std::string entry; std::getline(list, entry, ',');) {
            if (entry.empty() || entry.find_first_of(" /@") != std::string::npos) {
              throw std::invalid_argument(entry);
            }
            c.api.allowed_hosts.push_back(entry);
          }
        },
        "comma-separated Host values answered, e.g. jobs.example.org (a name alone: any port); "
        "others get 421 (DNS rebinding). Default with --auth off: localhost, 127.0.0.1, [::1] "
        "and --host, with the port; with --auth required: any"}},
      {"submit-rate-per-s",
       {[](Config& c, const std::string& v) { c.api.submit_rate_per_s = ToDouble(v); },
        "submissions per second per token; 0 = unlimited (10)"}},
      {"submit-burst",
       {[](Config& c, const std::string& v) { c.api.submit_burst = ToDouble(v); },
        "submissions a token may make at once before the rate applies (100)"}},
      {"sweep-submit-rate-per-s",
       {[](Config& c, const std::string& v) { c.api.sweep_submit_rate_per_s = ToDouble(v); },
        "sweep submissions (and extensions) per second per token; 0 = unlimited (0.2)"}},
      {"sweep-submit-burst",
       {[](Config& c, const std::string& v) { c.api.sweep_submit_burst = ToDouble(v); },
        "sweeps a token may submit at once before the sweep rate applies (10)"}},
      {"tls-cert",
       {[](Config& c, const std::string& v) { c.api.tls_cert = v; },
        "PEM certificate (chain): serve HTTPS in-process (with --tls-key)"}},
      {"tls-key", {[](Config& c, const std::string& v) { c.api.tls_key = v; }, "PEM private key"}},
      {"web-root",
       {[](Config& c, const std::string& v) { c.api.web_root = v; },
        "the dashboard's built files, served at / (web/dist beside the build directory)"}},
  };
}

// Where jobs run: the executor and Slurm's settings.
OptionTable SlurmOptions() {
  return {
      {"executor",
       {[](Config& c, const std::string& v) {
          if (v != "local" && v != "slurm") throw std::invalid_argument(v);
          c.executor = v;
        },
        "local (the worker pool) or slurm: sweeps of --slurm-route-min-points or more and the "
        "kinds of --slurm-route-kinds go to Slurm, as does any request with \"executor\": "
        "\"slurm\" (local)"}},
      {"slurm-partition",
       {[](Config& c, const std::string& v) { c.slurm.partition = v; },
        "with --executor slurm: the partition jobs go to (required)"}},
      {"slurm-shared-dir",
       {[](Config& c, const std::string& v) { c.slurm.shared_dir = v; },
        "with --executor slurm: a directory the server and every node see, for spec and "
        "result files (required)"}},
      {"slurm-max-array",
       {[](Config& c, const std::string& v) { c.slurm.max_array = ToInt(v); },
        "array tasks per sbatch at most (1000)"}},
      {"slurm-chunk",
       {[](Config& c, const std::string& v) { c.slurm.chunk = ToInt(v); },
        "sweep children per array task (10)"}},
      {"slurm-account",
       {[](Config& c, const std::string& v) { c.slurm.account = v; }, "sbatch --account"}},
      {"slurm-time-limit",
       {[](Config& c, const std::string& v) { c.slurm.time_limit = v; },
        "sbatch --time per task, Slurm's syntax (e.g. 30:00)"}},
      {"slurm-poll-s",
       {[](Config& c, const std::string& v) { c.slurm.poll_s = ToDouble(v); },
        "how often squeue and the result files are read (0.5)"}},
      {"slurm-fast-poll-s",
       {[](Config& c, const std::string& v) { c.slurm.fast_poll_s = ToDouble(v); },
        "how often squeue is read for up to 5 s after an sbatch, until no task is PENDING "
        "(0.1; set it to slurm-poll-s to poll evenly, e.g. on a busy controller)"}},
      {"slurm-route-min-points",
       {[](Config& c, const std::string& v) { c.routing.min_sweep_points = ToInt(v); },
        "sweeps with at least this many points go to Slurm (100)"}},
      {"slurm-route-kinds",
       {[](Config& c, const std::string& v) {
          c.routing.kinds.clear();
          std::stringstream in(v);
          for (std::string k; std::getline(in, k, ',');) {
            if (!k.empty()) c.routing.kinds.insert(k);
          }
        },
        "comma-separated kinds whose jobs always go to Slurm (nn_fk)"}},
  };
}

// One table for flags and config-file keys: "--max-body-bytes" ⇔ "max_body_bytes".
const OptionTable& ConfigOptions() {
  static const auto& options = *[] {
    auto* all = new OptionTable(ServiceOptions());
    all->merge(HttpOptions());
    all->merge(SlurmOptions());
    return all;
  }();
  return options;
}

std::string Apply(Config& config, const std::string& key, const std::string& value) {
  const auto it = ConfigOptions().find(key);
  if (it == ConfigOptions().end()) return "unknown option '" + key + "'";
  try {
    it->second.first(config, value);
  } catch (const std::exception&) {
    return "invalid value '" + value + "' for " + key;
  }
  return "";
}

std::string LoadConfigFile(const std::string& path, Config& config) {
  std::ifstream in(path);
  if (!in) return "cannot read config file " + path;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    return "config file " + path + " is not valid JSON: " + e.what();
  }
  if (!j.is_object()) return "config file " + path + " must hold a JSON object";
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string key = it.key();
    for (char& c : key) {
      if (c == '_') c = '-';
    }
    std::string value = it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    if (it.value().is_array()) {  // a list option ("allowed_hosts": ["a", "b"]) as "a,b"
      value.clear();
      for (const auto& item : *it) {
        if (!item.is_string()) return path + ": " + key + " must be a list of strings";
        if (!value.empty()) value += ',';
        value += item.get<std::string>();
      }
    }
    if (auto err = Apply(config, key, value); !err.empty()) return path + ": " + err;
  }
  return "";
}

}  // namespace

std::string ServeUsage() {
  std::ostringstream out;
  out << "usage: cablessail serve [--config FILE.json] [--OPTION VALUE ...]\n";
  for (const auto& [name, option] : ConfigOptions())
    out << "  --" << name << "  " << option.second << "\n";
  return out.str();
}

std::string ParseServeArgs(const std::vector<std::string>& args, Config& config) {
  for (size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] == "--config") {
      if (auto err = LoadConfigFile(args[i + 1], config); !err.empty()) return err;
    }
  }
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i].rfind("--", 0) != 0) return "unexpected argument '" + args[i] + "'";
    std::string key = args[i].substr(2), value;
    if (const auto eq = key.find('='); eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
    } else {
      if (i + 1 >= args.size()) return "option --" + key + " needs a value";
      value = args[++i];
    }
    if (key == "config") continue;
    if (auto err = Apply(config, key, value); !err.empty()) return err;
  }
  if (config.port < 0 || config.port > 65535) return "port must be 0..65535";
  if (config.service.lease_s <= 0) return "lease-s must be > 0";
  if (config.service.max_attempts < 1) return "max-attempts must be >= 1";
  if (config.service.max_sweep_points < 1) return "max-sweep-points must be >= 1";
  if (!(config.service.max_sweep_work > 0)) return "max-sweep-work must be > 0";
  if (config.service.max_queued_children < 1) return "max-queued-children must be >= 1";
  if (config.service.work.max_search_evaluations < 2 ||
      config.service.work.max_search_evaluations > jobs::kMaxSearchEvaluationsCeiling) {
    return "max-search-evaluations must be 2.." +
           std::to_string(jobs::kMaxSearchEvaluationsCeiling);
  }
  if (config.service.max_timeout_s <= 0) return "max-timeout-s must be > 0";
  if (config.api.http_threads < 1) return "http-threads must be >= 1";
  if (config.api.head_timeout_s <= 0) return "head-timeout-s must be > 0";
  if (config.api.auth_cache_s < 0) return "auth-cache-s must be >= 0";
  if (config.api.submit_rate_per_s < 0 || config.api.submit_burst < 1) {
    return "submit-rate-per-s must be >= 0 and submit-burst >= 1";
  }
  if (config.api.sweep_submit_rate_per_s < 0 || config.api.sweep_submit_burst < 1) {
    return "sweep-submit-rate-per-s must be >= 0 and sweep-submit-burst >= 1";
  }
  if (config.api.tls_cert.empty() != config.api.tls_key.empty()) {
    return "--tls-cert and --tls-key go together";
  }
  if (!config.api.auth_required && !IsLoopback(config.host)) {
    return "refusing to serve " + config.host +
           " without authentication: anyone who can reach it could read and cancel every "
           "job. --auth off is allowed only on loopback (127.0.0.1, ::1, localhost); use --auth "
           "required and create tokens with `cablessail token create`";
  }
  if (config.executor == "slurm") {
    if (config.slurm.partition.empty() || config.slurm.shared_dir.empty())
      return "--executor slurm needs --slurm-partition and --slurm-shared-dir";
    if (config.slurm.max_array < 1 || config.slurm.chunk < 1 || config.slurm.poll_s <= 0 ||
        config.slurm.fast_poll_s <= 0)
      return "slurm-max-array and slurm-chunk must be >= 1, slurm-poll-s and slurm-fast-poll-s > 0";
    if (config.routing.min_sweep_points < 1) return "slurm-route-min-points must be >= 1";
  }
  config.slurm.max_attempts = config.service.max_attempts;
  config.service.heartbeat_s = std::min(0.5, config.service.lease_s / 4);
  return "";
}

bool IsLoopback(const std::string& host) {
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return host == "localhost";
}

}  // namespace cablessail::server
