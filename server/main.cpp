// cablessail: serve the job API, or run one job in-process. main() wires; it does not compute.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>
#include <thread>

#include "api/http_api.hpp"
#include "api/static_assets.hpp"
#include "api/sweep_json.hpp"
#include "jobs/core/request.hpp"
#include "jobs/queue/service.hpp"
#include "jobs/slurm/slurm_executor.hpp"
#include "jobs/slurm/slurm_files.hpp"
#include "jobs/sweep/sweep.hpp"
#include "jobs/sweep/sweep_statistics.hpp"
#include "server/admin.hpp"
#include "server/client.hpp"
#include "server/config.hpp"
#include "server/predict_cli.hpp"

namespace {

using namespace cablessail;

constexpr const char* kUsage =
    "usage: cablessail serve [options]   serve the HTTP API (see: cablessail serve --help)\n"
    "       cablessail run FILE|- [--csv] [--threads N]\n"
    "                                    run one job (or sweep) request in-process; result JSON\n"
    "                                    (or the sweep's table, JSON or CSV) on stdout\n"
    "       cablessail run SWEEP --statistics COLUMN [--above X|--below X|--equals V]\n"
    "                      [--quantiles 0.05,0.5,0.95] [--method wilson|clopper_pearson]\n"
    "                                    a sweep's statistics of one column instead of its table\n"
    "       cablessail predict RESULT.json INPUTS.csv\n"
    "                                    what a saved nn_fk or fk_poly result predicts for the\n"
    "                                    CSV's rows; CSV with an outside_training_range column\n"
    "       cablessail run-chunk DIR TASK   one Slurm array task: the children of "
    "DIR/task-TASK.json\n"
    "       cablessail submit|get|list|result|cancel|watch ...   client of a server (see: "
    "cablessail help)\n"
    "       cablessail token create|list|revoke ...   API tokens (see: cablessail token)\n"
    "       cablessail purge --older-than 90d [--keep-tagged] [--project P] [--dry-run]\n"
    "       cablessail backup --db PATH --to FILE   online copy of the database (server may run)\n"
    "       cablessail version\n";

int Serve(const std::vector<std::string>& args) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << server::ServeUsage();
    return 0;
  }
  server::Config config;
  if (auto err = server::ParseServeArgs(args, config); !err.empty()) {
    std::cerr << "cablessail serve: " << err << "\n" << server::ServeUsage();
    return 2;
  }
  // Signals are taken by one thread with sigwait, so no handler runs inside library code.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  signal(SIGPIPE, SIG_IGN);

  try {
    jobs::Store store(config.db_path, config.store);
    jobs::JobService service(store, jobs::BuiltinKinds(), config.service);
    if (config.api.web_root.empty()) config.api.web_root = api::DefaultWebRoot("/proc/self/exe");
    if (config.executor == "slurm") {
      config.slurm.max_result_bytes = config.service.max_result_bytes;
      service.AttachExecutor(std::make_unique<jobs::SlurmExecutor>(store, config.slurm),
                             config.routing);
    }
    api::HttpApi http(service, config.api);
    const int port = http.Bind(config.host, config.port);
    if (port < 0) {
      std::cerr << "cablessail serve: cannot bind " << config.host << ":" << config.port << "\n";
      return 1;
    }
    service.Start();
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&signals, &sig);
      std::cerr << "cablessail: signal " << sig << ", shutting down\n";
      http.Stop();
    });
    std::cout << "cablessail " << jobs::EngineVersion() << " listening on "
              << (config.api.tls_cert.empty() ? "http://" : "https://") << config.host << ":"
              << port << " (db " << config.db_path << ", " << service.worker_count()
              << " workers, executor " << config.executor << ", auth "
              << (config.api.auth_required ? "required" : "off") << ")" << std::endl;
    http.Listen();
    // Stop accepting first, then let running jobs finish within the grace period.
    service.Stop(config.shutdown_grace_s);
    if (waiter.joinable()) {
      pthread_kill(waiter.native_handle(), SIGTERM);  // wakes sigwait if Listen ended otherwise
      waiter.join();
    }
    std::cerr << "cablessail: stopped\n";
  } catch (const std::exception& e) {
    std::cerr << "cablessail serve: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

// SQLite's online backup: a consistent copy even while a server writes; restore by pointing
// `serve --db` at the copy.
int Backup(const std::vector<std::string>& args) {
  std::string db, to;
  for (size_t i = 0; i + 1 < args.size(); i += 2) {
    if (args[i] == "--db") db = args[i + 1];
    if (args[i] == "--to") to = args[i + 1];
  }
  if (db.empty() || to.empty() || args.size() != 4) {
    std::cerr << "usage: cablessail backup --db PATH --to FILE\n";
    return 2;
  }
  for (const std::string& path : {to, jobs::ResultArtifacts::FolderFor(to)}) {
    if (access(path.c_str(), F_OK) == 0) {
      std::cerr << "cablessail backup: " << path << " exists; not overwriting it\n";
      return 2;
    }
  }
  int artifacts = 0;
  try {
    artifacts = jobs::BackupDatabase(db, to);
  } catch (const std::exception& e) {
    std::cerr << "cablessail backup: " << e.what() << "\n";
    return 1;
  }
  std::cout << "backed up " << db << " to " << to;
  if (artifacts > 0) {
    std::cout << " and " << artifacts << " result file(s) to "
              << jobs::ResultArtifacts::FolderFor(to);
  }
  std::cout << "\n";
  return 0;
}

// A sweep request (`axes` and `base`) runs every point here on all cores and prints the table;
// exit 0 when every point succeeded, 1 when any failed, 2 when the request is invalid. With
// `statistics` (column, above, ...) it prints the statistics document of GET
// /v1/sweeps/{id}/statistics instead of the table.
int RunSweep(const jobs::json& body, bool csv, int threads,
             const std::map<std::string, std::string>& statistics) {
  auto parsed = jobs::ParseSweepRequest(body, jobs::BuiltinKinds(), jobs::SweepLimits{});
  if (auto* problem = std::get_if<jobs::Problem>(&parsed)) {
    std::cerr << problem->ToJson().dump(2) << "\n";
    return 2;
  }
  const auto& prepared = std::get<jobs::PreparedSweep>(parsed);
  std::optional<jobs::StatisticsQuery> query;
  if (!statistics.empty()) {
    auto q = jobs::ParseStatisticsQuery(statistics, prepared.definition);
    if (auto* problem = std::get_if<jobs::Problem>(&q)) {
      std::cerr << problem->ToJson().dump(2) << "\n";
      return 2;
    }
    query = std::get<jobs::StatisticsQuery>(q);
  }
  std::function<void(int, int)> progress;
  if (isatty(STDERR_FILENO)) {
    progress = [](int done, int total) { std::fprintf(stderr, "\r%d/%d points", done, total); };
  }
  const auto rows = jobs::RunSweepLocally(prepared, jobs::BuiltinKinds(), threads, progress);
  if (progress) std::fprintf(stderr, "\n");
  if (query) {
    const auto s = jobs::SweepStatistics(prepared.definition, rows, *query);
    if (auto* problem = std::get_if<jobs::Problem>(&s)) {
      std::cerr << problem->ToJson().dump(2) << "\n";
      return 2;
    }
    std::cout << std::get<jobs::json>(s).dump(2) << "\n";
  } else {
    std::cout << (csv ? api::SweepCsv(prepared.definition, rows)
                      : jobs::SweepTableJson(prepared.definition, rows) + "\n");
  }
  for (const auto& row : rows) {
    if (row.state != jobs::JobState::kSucceeded) return 1;
  }
  return 0;
}

int Run(std::vector<std::string> args) {
  bool csv = false;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // --statistics COLUMN and its companions become the statistics query's parameters.
  static const std::map<std::string, std::string> kStatisticsFlags = {
      {"--statistics", "column"}, {"--above", "above"},         {"--below", "below"},
      {"--equals", "equals"},     {"--quantiles", "quantiles"}, {"--method", "method"}};
  std::map<std::string, std::string> statistics;
  for (size_t i = 0; i < args.size();) {
    if (kStatisticsFlags.count(args[i]) && i + 1 < args.size()) {
      statistics[kStatisticsFlags.at(args[i])] = args[i + 1];
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
    } else if (args[i] == "--csv") {
      csv = true;
      args.erase(args.begin() + static_cast<long>(i));
    } else if (args[i] == "--threads" && i + 1 < args.size()) {
      threads = std::max(1, std::atoi(args[i + 1].c_str()));
      args.erase(args.begin() + static_cast<long>(i), args.begin() + static_cast<long>(i) + 2);
    } else {
      ++i;
    }
  }
  if (args.size() != 1) {
    std::cerr << kUsage;
    return 2;
  }
  std::string text;
  if (args[0] == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), {});
  } else {
    std::ifstream in(args[0]);
    if (!in) {
      std::cerr << "cablessail run: cannot read " << args[0] << "\n";
      return 2;
    }
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  jobs::json body;
  try {
    body = jobs::json::parse(text);
  } catch (const jobs::json::exception& e) {
    std::cerr << jobs::MakeProblem(jobs::Code::kBadRequest,
                                   std::string("the request is not valid JSON: ") + e.what())
                     .ToJson()
                     .dump(2)
              << "\n";
    return 2;
  }
  if (body.is_object() && body.contains("axes") && body.contains("base")) {
    return RunSweep(body, csv, threads, statistics);
  }
  if (!statistics.empty()) {
    std::cerr << "cablessail run: --statistics and its options need a sweep request\n";
    return 2;
  }
  auto parsed = jobs::ParseJobRequest(body, jobs::BuiltinKinds());
  if (auto* problem = std::get_if<jobs::Problem>(&parsed)) {
    std::cerr << problem->ToJson().dump(2) << "\n";
    return 2;
  }
  const auto& request = std::get<jobs::JobRequest>(parsed);
  jobs::RunContext context;
  if (isatty(STDERR_FILENO)) {
    context.progress = [last = -1](double fraction) mutable {
      const int percent = static_cast<int>(fraction * 100);
      if (percent != last) {
        last = percent;
        std::fprintf(stderr, "\r%3d%%", percent);
        if (percent == 100) std::fprintf(stderr, "\n");
      }
      return true;
    };
  }
  auto outcome = request.kind->Run(request.spec, context);
  if (!outcome.result) {
    std::cerr << outcome.error.ToJson().dump(2) << "\n";
    return 1;
  }
  std::cout << outcome.result->dump(2) << "\n";
  return 0;
}

// What a Slurm array task runs (jobs/slurm/slurm_executor.hpp): exit 0 when every child has a
// result file, 1 when one could not be written, 2 on a usage error.
int RunChunkCommand(const std::vector<std::string>& args) {
  if (args.size() != 2 || args[1].empty() ||
      args[1].find_first_not_of("0123456789") != std::string::npos) {
    std::cerr << "usage: cablessail run-chunk DIR TASK\n";
    return 2;
  }
  try {
    return jobs::RunChunk(args[0], std::stoi(args[1]), jobs::BuiltinKinds());
  } catch (const std::exception& e) {
    std::cerr << "cablessail run-chunk: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  cablessail::jobs::KeepFreedMemoryForReuse();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  if (command == "serve") return Serve(args);
  if (command == "run") return Run(args);
  if (command == "run-chunk") return RunChunkCommand(args);
  if (command == "predict") return cablessail::server::PredictCommand(args);
  if (cablessail::server::IsClientCommand(command))
    return cablessail::server::RunClient(command, args);
  if (command == "token") return cablessail::server::TokenCommand(args);
  if (command == "purge") return cablessail::server::PurgeCommand(args);
  if (command == "backup") return Backup(args);
  if (command == "version" || command == "--version") {
    std::cout << "cablessail " << cablessail::jobs::EngineVersion() << "\n";
    return 0;
  }
  if (command == "help" || command == "--help") {
    std::cout << kUsage << cablessail::server::ClientUsage();
    return 0;
  }
  std::cerr << kUsage;
  return 2;
}
