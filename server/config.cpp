#include "server/config.hpp"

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

// One table for flags and config-file keys: "--max-body-bytes" ⇔ "max_body_bytes".
const std::map<std::string, std::pair<Setter, std::string>>& Options() {
  static const std::map<std::string, std::pair<Setter, std::string>> options = {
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
      {"listen-backlog",
       {[](Config& c, const std::string& v) { c.api.listen_backlog = ToInt(v); },
        "connections queued by the kernel before accept (1024)"}},
      {"read-timeout-s",
       {[](Config& c, const std::string& v) { c.api.read_timeout_s = ToInt(v); },
        "longest pause between two reads of a request (5)"}},
      {"keep-alive-s",
       {[](Config& c, const std::string& v) { c.api.keep_alive_timeout_s = ToInt(v); },
        "idle keep-alive connections are closed after this (5)"}},
      {"http-threads",
       {[](Config& c, const std::string& v) { c.api.http_threads = ToInt(v); },
        "connections served at once, a thread each, started on demand (4096)"}},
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
  return options;
}

std::string Apply(Config& config, const std::string& key, const std::string& value) {
  const auto it = Options().find(key);
  if (it == Options().end()) return "unknown option '" + key + "'";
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
    const std::string value =
        it.value().is_string() ? it.value().get<std::string>() : it.value().dump();
    if (auto err = Apply(config, key, value); !err.empty()) return path + ": " + err;
  }
  return "";
}

}  // namespace

std::string ServeUsage() {
  std::ostringstream out;
  out << "usage: cablessail serve [--config FILE.json] [--OPTION VALUE ...]\n";
  for (const auto& [name, option] : Options())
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
  if (config.service.max_timeout_s <= 0) return "max-timeout-s must be > 0";
  if (config.api.http_threads < 1) return "http-threads must be >= 1";
  config.service.heartbeat_s = std::min(0.5, config.service.lease_s / 4);
  return "";
}

}  // namespace cablessail::server
