// Slurm executor figures (issue 15), a timing binary against a running Slurm
// (deploy/slurm/up.sh: two slurmd nodes on this machine) through the real service and SQLite file:
//   a 1,000-point mission_check sweep via Slurm with K-child chunks vs the local executor on the
//   same 2 cores: throughput ratio (target ≥ 80 %)
//   submit → first child running via Slurm (≤ 3 s)
//   the service's bookkeeping per child: ingest + tracking time / children (≤ 1 ms)
//   "sampling": a Sobol' tolerance sweep (issue 24) whose statistics must be the same text on
//   both executors
// Run: eval "$(deploy/slurm/up.sh)"; build/bench_jobs_slurm build/cablessail [K] [points]
// [margin|grid|grid_no_roll|sampling]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "jobs/queue/service.hpp"
#include "jobs/slurm/slurm_executor.hpp"
#include "jobs/slurm/slurm_files.hpp"
#include "jobs/store/slurm_store.hpp"
#include "jobs/sweep/sweep_statistics.hpp"
#include "tests/support/sc_tolerance_sweep.hpp"

namespace cablessail::jobs {
namespace {

using Clock = std::chrono::steady_clock;

// "margin": margins 1-3 of one spacecraft; its points share one set of curves through the memo
// (each process's own), so a child is mostly queue, JSON and store.
// "grid": cable radius x boom length (points / 40 x 40), a full check per child with the kind's
// defaults (attitude, trapezoid roll), as a design study over the hardware is; "grid_no_roll":
// the same without the roll cases (a child ~1/3 of the CPU). "sampling": `points` Sobol'
// samples of Solar Cruiser's cable radius ~ N(0.02, 0.002) m (attitude, roll none).
json MissionSweep(const std::string& workload, int points, const char* executor) {
  json body = {{"kind", "mission_check"},
               {"executor", executor},
               {"collect", {{"outcome", "/outcome"}, {"tension_n", "/required_tension_n"}}},
               {"reuse", "never"}};
  if (workload == "sampling") {
    body.update(testing::ScToleranceSweep("sobol", points));
  } else if (workload == "grid" || workload == "grid_no_roll") {
    const int lengths = 40, radii = std::max(1, points / lengths);
    body["base"] = {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", json::object()}}},
                    {"boom_length", "given"}};
    if (workload == "grid_no_roll") body["base"]["roll_method"] = "none";
    body["axes"] = {{{"path", "/spacecraft/boom/cable_radius_m"},
                     {"range", {{"from", 0.01}, {"to", 0.04}, {"points", radii}}}},
                    {{"path", "/spacecraft/boom/length_m"},
                     {"range", {{"from", 25}, {"to", 60}, {"points", lengths}}}}};
  } else {
    body["base"] = {
        {"spacecraft", "solar_cruiser"}, {"control", "attitude"}, {"roll_method", "none"}};
    body["axes"] = {{{"path", "/margin"}, {"range", {{"from", 1}, {"to", 3}, {"points", points}}}}};
  }
  return body;
}

struct Timing {
  double total_s = 0, first_running_s = -1;
  std::int64_t succeeded = 0;
  std::string statistics;  // of tension_n above 95 N with quantiles, as the API sends it
  double statistics_ms = 0;
};

// The sweep's statistics text (GET /v1/sweeps/{id}/statistics?column=tension_n&above=95&
// quantiles=0.05,0.5,0.95) and the time to read the table and compute them.
void Statistics(JobService& service, const std::string& id, Timing& t) {
  const auto start = Clock::now();
  const auto table = service.SweepTable(id, Principal::Local());
  const std::map<std::string, std::string> params = {
      {"column", "tension_n"}, {"above", "95"}, {"quantiles", "0.05,0.5,0.95"}};
  const auto q = ParseStatisticsQuery(params, table->definition);
  const auto s = SweepStatistics(table->definition, table->rows, std::get<StatisticsQuery>(q));
  t.statistics_ms = 1e3 * std::chrono::duration<double>(Clock::now() - start).count();
  t.statistics = std::holds_alternative<json>(s) ? std::get<json>(s).dump() : "";
}

// Submits the sweep and polls the store every 5 ms until no child is queued or running.
Timing RunSweep(JobService& service, const json& body) {
  const auto who = Principal::Local();
  const auto start = Clock::now();
  auto out = service.SubmitSweep(body, std::nullopt, who);
  if (auto* p = std::get_if<Problem>(&out)) {
    std::fprintf(stderr, "submit failed: %s\n", p->ToJson().dump().c_str());
    std::exit(1);
  }
  const std::string id = std::get<SweepSubmitResult>(out).sweep.id;
  Timing t;
  for (;;) {
    const auto s = service.GetSweep(id, who);
    const double now = std::chrono::duration<double>(Clock::now() - start).count();
    if (t.first_running_s < 0 && (s->counts.running > 0 || s->counts.succeeded > 0))
      t.first_running_s = now;
    if (s->counts.queued == 0 && s->counts.running == 0) {
      t.total_s = now;
      t.succeeded = s->counts.succeeded;
      Statistics(service, id, t);
      return t;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The service's cost per finished child with nothing else on the CPU: `points` children are
// claimed, computed in-process by run-chunk (real result files), then one poll ingests them all.
double IngestPerChildMs(const std::string& dir, const std::string& binary, int points, int k) {
  Store store(dir + "/ingest.db");
  ServiceOptions o;
  o.workers = 0;
  JobService service(store, BuiltinKinds(), o);
  SlurmOptions s;
  s.partition = "debug";
  s.shared_dir = dir + "/ingest";
  s.binary = binary;
  service.SubmitSweep(MissionSweep("margin", points, "local"), std::nullopt, Principal::Local());
  store.WriteWith([](Connection& db) { db.Exec("UPDATE jobs SET executor = 'slurm'"); });
  std::vector<std::pair<std::string, std::string>> ids;
  const auto claim_start = Clock::now();
  const auto claims = ClaimForSlurm(store, points);
  const double claim_s = std::chrono::duration<double>(Clock::now() - claim_start).count();
  for (const auto& claim : claims) {
    const std::string sub = s.shared_dir + "/" + claim.submission;
    std::filesystem::create_directories(sub);
    for (size_t t = 0; t * k < claim.children.size(); ++t) {
      const auto first = claim.children.begin() + static_cast<long>(t * k);
      const auto last =
          claim.children.begin() + static_cast<long>(std::min(claim.children.size(), (t + 1) * k));
      WriteTaskFile(sub + "/" + TaskFileName(static_cast<int>(t)), {first, last});
      RunChunk(sub, static_cast<int>(t), BuiltinKinds());
      for (auto c = first; c != last; ++c) ids.emplace_back(c->id, "bench_" + std::to_string(t));
    }
  }
  const auto record_start = Clock::now();
  RecordSlurmIds(store, ids);
  const double record_s = std::chrono::duration<double>(Clock::now() - record_start).count();
  std::printf("claiming %d children for Slurm %.1f ms, recording their Slurm ids %.1f ms\n", points,
              1e3 * claim_s, 1e3 * record_s);
  SlurmExecutor executor(store, s);
  const auto start = Clock::now();
  executor.Tick();
  const double s_total = std::chrono::duration<double>(Clock::now() - start).count();
  if (executor.stats().ingested != points)
    std::fprintf(stderr, "ingested %lld of %d\n",
                 static_cast<long long>(executor.stats().ingested.load()), points);
  std::printf(
      "one poll ingesting %d finished children (idle CPU): %.3f ms per child "
      "(result files %.3f ms, store writes %.3f ms; local workers pay the store writes "
      "too)\n",
      points, 1e3 * s_total / points, 1e3 * executor.stats().files_s / points,
      1e3 * executor.stats().store_s / points);
  return 1e3 * s_total / points;
}

int Main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: %s CABLESSAIL_BINARY [K=50] [POINTS=1000] [margin|grid|grid_no_roll]\n",
                 argv[0]);
    return 2;
  }
  const int k = argc > 2 ? std::atoi(argv[2]) : 50;
  const int points = argc > 3 ? std::atoi(argv[3]) : 1000;
  const std::string workload = argc > 4 ? argv[4] : "margin";
  char tmpl[] = "/tmp/cablessail-bench-slurm-XXXXXX";
  const std::string dir = mkdtemp(tmpl);
  Timing local, slurm;
  {
    Store store(dir + "/local.db");
    ServiceOptions o;
    o.workers = 2;
    JobService service(store, BuiltinKinds(), o);
    service.Start();
    local = RunSweep(service, MissionSweep(workload, points, "local"));
    service.Stop(1);
  }
  const SlurmExecutor* executor = nullptr;
  double bookkeeping_s = 0, files_s = 0, store_s = 0;
  std::int64_t ingested = 0, polls = 0;
  {
    Store store(dir + "/slurm.db");
    ServiceOptions o;
    o.workers = 0;
    JobService service(store, BuiltinKinds(), o);
    SlurmOptions s;
    s.partition = "debug";
    s.shared_dir = dir + "/shared";
    s.chunk = k;
    s.binary = argv[1];
    auto owned = std::make_unique<SlurmExecutor>(store, s);
    executor = owned.get();
    service.AttachExecutor(std::move(owned), ExecutorRouting{});
    service.Start();
    slurm = RunSweep(service, MissionSweep(workload, points, "slurm"));
    bookkeeping_s = executor->stats().bookkeeping_s;
    files_s = executor->stats().files_s;
    store_s = executor->stats().store_s;
    ingested = executor->stats().ingested;
    polls = executor->stats().polls;
    service.Stop(1);
  }
  IngestPerChildMs(dir, argv[1], points, k);
  std::filesystem::remove_all(dir);
  const double local_rate = local.succeeded / local.total_s;
  const double slurm_rate = slurm.succeeded / slurm.total_s;
  std::printf("%s sweep, %lld points, chunk K=%d, 2 cores, 2 slurmd nodes\n", workload.c_str(),
              static_cast<long long>(local.succeeded), k);
  std::printf("local executor (2 workers): %.2f s, %.0f children/s (%lld succeeded)\n",
              local.total_s, local_rate, static_cast<long long>(local.succeeded));
  std::printf("slurm executor:             %.2f s, %.0f children/s (%lld succeeded)\n",
              slurm.total_s, slurm_rate, static_cast<long long>(slurm.succeeded));
  std::printf("throughput slurm / local:   %.0f %%   (target >= 80 %%)\n",
              100.0 * slurm_rate / local_rate);
  std::printf("submit -> first child running via Slurm: %.2f s   (target <= 3 s)\n",
              slurm.first_running_s);
  std::printf("bookkeeping per child: %.3f ms over %lld children, %lld polls   (target <= 1 ms)\n",
              1e3 * bookkeeping_s / std::max<std::int64_t>(1, ingested),
              static_cast<long long>(ingested), static_cast<long long>(polls));
  std::printf("  of which result files %.3f ms, store writes %.3f ms per child\n",
              1e3 * files_s / std::max<std::int64_t>(1, ingested),
              1e3 * store_s / std::max<std::int64_t>(1, ingested));
  std::printf("statistics of tension_n (%.1f / %.1f ms local / slurm): %s\n", local.statistics_ms,
              slurm.statistics_ms,
              local.statistics.empty()               ? "none"
              : local.statistics == slurm.statistics ? "the same text on both executors"
                                                     : "DIFFER between the executors");
  return local.statistics == slurm.statistics ? 0 : 1;
}

}  // namespace
}  // namespace cablessail::jobs

int main(int argc, char** argv) { return cablessail::jobs::Main(argc, argv); }
