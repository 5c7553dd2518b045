// Sampling-sweep benchmarks against issue 24's targets:
//   statistics of one column over a 100,000-row table (moments, 3 bootstrap quantiles,
//   an exceedance with its convergence; and a Saltelli design's Sobol' indices)     ≤ 300 ms
//   10,000 mission_check Sobol' samples (attitude, roll none) through the queue, 2 workers ≤ 60 s
// Run: build/bench_jobs_sampling --benchmark_filter=Statistics  (the queue run takes minutes:
//      --benchmark_filter=Queue)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "jobs/queue/service.hpp"
#include "jobs/sweep/sweep.hpp"
#include "jobs/sweep/sweep_statistics.hpp"
#include "tests/support/sc_tolerance_sweep.hpp"
#include "tests/support/solar_cruiser_closed_form.hpp"

namespace cablessail::jobs {
namespace {

constexpr double kSc = testing::kScTensionTimesRadiusNm;  // T·r (N·m)

json Tolerances(int samples, const std::string& sampling, int axes) {
  json request = testing::ScToleranceSweep(sampling, samples, axes > 1);
  request["reuse"] = "never";
  return request;
}

// A finished 100,000-row table as the workers would leave it: T = kSc / r · margin / 2 (columns
// in name order: outcome, tension_n), without running the kind.
struct Table {
  SweepDefinition definition;
  std::vector<SweepRow> rows;
};

Table SyntheticTable(const std::string& sampling, int samples, int axes) {
  const auto parsed =
      ParseSweepRequest(Tolerances(samples, sampling, axes), BuiltinKinds(), SweepLimits{});
  const auto& prepared = std::get<PreparedSweep>(parsed);
  Table t{prepared.definition, {}};
  for (const auto& c : prepared.children) {
    const double margin = axes > 1 ? c.values[1].get<double>() : 2.0;
    const double tension = kSc / c.values[0].get<double>() * margin / 2.0;
    SweepRow row;
    row.index = c.index;
    row.point = c.values.dump();
    row.state = JobState::kSucceeded;
    row.collected = json::array({tension > 200 ? "fail" : "pass", tension}).dump();
    t.rows.push_back(std::move(row));
  }
  return t;
}

void RunStatistics(benchmark::State& state, const Table& t) {
  const std::map<std::string, std::string> params = {{"column", "tension_n"}, {"above", "95"}};
  for (auto _ : state) {
    const auto q = ParseStatisticsQuery(params, t.definition);
    auto s = SweepStatistics(t.definition, t.rows, std::get<StatisticsQuery>(q));
    benchmark::DoNotOptimize(s);
  }
  state.counters["rows"] = static_cast<double>(t.rows.size());
}

void BM_Statistics100kSobol(benchmark::State& state) {
  static const Table t = SyntheticTable("sobol", 100000, 1);
  RunStatistics(state, t);
}
BENCHMARK(BM_Statistics100kSobol)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Statistics100kSaltelli(benchmark::State& state) {
  static const Table t = SyntheticTable("saltelli", 25000, 2);  // 25,000 × (2 + 2) rows
  RunStatistics(state, t);
}
BENCHMARK(BM_Statistics100kSaltelli)->Unit(benchmark::kMillisecond)->UseRealTime();

struct TempDb {
  std::string dir;
  TempDb() {
    char tmpl[] = "/tmp/cablessail-bench-XXXXXX";
    dir = mkdtemp(tmpl);
  }
  ~TempDb() { std::filesystem::remove_all(dir); }
  std::string path() const { return dir + "/bench.db"; }
};

// Submission to the last child done, through the real service, SQLite file and 2 workers.
void BM_QueueSobolMissionCheck(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    TempDb db;
    Store store(db.path());
    ServiceOptions options;
    options.workers = 2;
    JobService service(store, BuiltinKinds(), options);
    service.Start();
    state.ResumeTiming();
    const auto out =
        service.SubmitSweep(Tolerances(n, "sobol", 1), std::nullopt, Principal::Local());
    const std::string id = std::get<SweepSubmitResult>(out).sweep.id;
    for (;;) {
      const auto s = service.GetSweep(id, Principal::Local());
      if (s->counts.succeeded + s->counts.failed == n) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    state.PauseTiming();
    service.Stop(1.0);
    state.ResumeTiming();
  }
  state.counters["children_per_s"] =
      benchmark::Counter(n * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_QueueSobolMissionCheck)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace
}  // namespace cablessail::jobs

BENCHMARK_MAIN();
