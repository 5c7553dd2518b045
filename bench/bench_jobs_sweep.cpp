// Sweep benchmarks against the targets, through the real service and a real SQLite file:
//   submit a 10,000-point mission_check grid (validation + one transaction)   ≤ 2 s
//   /table of 10,000 rows as JSON and as CSV                                   ≤ 200 ms
//   cancelling a 10,000-point sweep                                            ≤ 1 s
//   children through the queue on 2 workers vs the kind run raw on 2 threads   ≥ 90 %
// Run: build/bench_jobs_sweep --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <thread>

#include "jobs/queue/service.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {
namespace {

struct TempDb {
  std::string dir;
  TempDb() {
    char tmpl[] = "/tmp/cablessail-bench-XXXXXX";
    dir = mkdtemp(tmpl);
  }
  ~TempDb() { std::filesystem::remove_all(dir); }
  std::string path() const { return dir + "/bench.db"; }
};

// margin (100 values) × max_tension_n (100 values) = 10,000 mission_check points.
json MissionGrid(int margins, int tensions) {
  json m = json::array(), t = json::array();
  for (int i = 0; i < margins; ++i) m.push_back(1.0 + 0.02 * i);
  for (int i = 0; i < tensions; ++i) t.push_back(100.0 + i);
  return {
      {"kind", "mission_check"},
      {"base", {{"spacecraft", "solar_cruiser"}, {"roll_method", "none"}}},
      {"axes", {{{"path", "/margin"}, {"values", m}}, {{"path", "/max_tension_n"}, {"values", t}}}},
      {"collect",
       {{"outcome", "/outcome"},
        {"tension_n", "/required_tension_n"},
        {"stroke_m", "/cable_displacement_m"},
        {"deflection_m", "/boom_displacement_m"},
        {"binding", "/binding/pitch_yaw"}}},
      {"reuse", "never"}};
}

void BM_SubmitMissionGrid10k(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    TempDb db;
    {
      Store store(db.path());
      ServiceOptions options;
      options.workers = 0;  // accept only: measure submission, not running
      JobService service(store, BuiltinKinds(), options);
      const json request = MissionGrid(100, 100);
      state.ResumeTiming();
      auto out = service.SubmitSweep(request, std::nullopt, Principal::Local());
      state.PauseTiming();
      if (!std::holds_alternative<SweepSubmitResult>(out)) state.SkipWithError("rejected");
    }
    state.ResumeTiming();
  }
}
BENCHMARK(BM_SubmitMissionGrid10k)->Unit(benchmark::kMillisecond)->Iterations(1);

// A stored 10,000-point sweep whose children have finished with five collected columns.
struct FinishedSweep {
  TempDb db;
  std::unique_ptr<Store> store;
  std::unique_ptr<JobService> service;
  std::string id;
  FinishedSweep() {
    store = std::make_unique<Store>(db.path());
    ServiceOptions options;
    options.workers = 0;
    service = std::make_unique<JobService>(*store, BuiltinKinds(), options);
    auto out = service->SubmitSweep(MissionGrid(100, 100), std::nullopt, Principal::Local());
    id = std::get<SweepSubmitResult>(out).sweep.id;
    Connection db_write(db.path(), false);
    db_write.Exec(
        "UPDATE jobs SET state = 'succeeded', collected = json_array('pass', 86.43859500397262, "
        "0.01283936251494211, 8.303080730161442, 'sia35_clock90') WHERE sweep_id = '" +
        id + "'");
  }
};

void BM_Table10kJson(benchmark::State& state) {
  FinishedSweep sweep;
  size_t bytes = 0;
  for (auto _ : state) {
    const auto table = sweep.service->SweepTable(sweep.id, Principal::Local());
    const std::string body = SweepTableJson(table->definition, table->rows);
    bytes = body.size();
    benchmark::DoNotOptimize(body.data());
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_Table10kJson)->Unit(benchmark::kMillisecond);

void BM_Table10kCsv(benchmark::State& state) {
  FinishedSweep sweep;
  for (auto _ : state) {
    const auto table = sweep.service->SweepTable(sweep.id, Principal::Local());
    const std::string body = SweepTableCsv(table->definition, table->rows);
    benchmark::DoNotOptimize(body.data());
  }
}
BENCHMARK(BM_Table10kCsv)->Unit(benchmark::kMillisecond);

void BM_Cancel10k(benchmark::State& state) {
  for (auto _ : state) {
    state.PauseTiming();
    auto sweep = std::make_unique<FinishedSweep>();
    Connection w(sweep->db.path(), false);
    w.Exec("UPDATE jobs SET state = 'queued', collected = NULL");
    state.ResumeTiming();
    sweep->service->CancelSweep(sweep->id, Principal::Local());
    state.PauseTiming();
    sweep.reset();
    state.ResumeTiming();
  }
}
BENCHMARK(BM_Cancel10k)->Unit(benchmark::kMillisecond)->Iterations(1);

// Children per second: a 200-point mission_check sweep through the queue on 2 workers, against
// the same 200 specs run by RunSweepLocally on 2 threads (the kind's raw throughput). Three sweeps:
// /0 margins of one spacecraft, whose points share one set of curves through the memo (a child is
// ~0.5 ms of engine, the queue's own cost shows); /1 cable radius x boom length, a full check per
// child (~20 ms, as a design study over the hardware); /2 the margin sweep with 10,000 points.
// cpu_ms_per_child is the process's CPU time per child over the run: on a machine shared with
// other work the wall-clock rate is set by the share of the cores the benchmark gets, the CPU a
// child costs is not (2000 / cpu_ms_per_child is the rate two idle cores would give).
json MissionGeometry(int n) {
  const int lengths = 20;
  return {{"kind", "mission_check"},
          {"base",
           {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", json::object()}}},
            {"boom_length", "given"},
            {"roll_method", "trapezoid"}}},
          {"axes",
           {{{"path", "/spacecraft/boom/cable_radius_m"},
             {"range", {{"from", 0.01}, {"to", 0.04}, {"points", n / lengths}}}},
            {{"path", "/spacecraft/boom/length_m"},
             {"range", {{"from", 25}, {"to", 60}, {"points", lengths}}}}}},
          {"collect", {{"tension_n", "/required_tension_n"}}},
          {"reuse", "never"}};
}

double CpuSeconds(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
double ProcessCpuSeconds() { return CpuSeconds(CLOCK_PROCESS_CPUTIME_ID); }
// The benchmark's own thread (it submits, then polls the sweep every 20 ms).
double ThisThreadCpuSeconds() { return CpuSeconds(CLOCK_THREAD_CPUTIME_ID); }

// Points of a sweep by benchmark argument: /2 is the 10,000-point margin sweep.
int SweepPoints(const benchmark::State& state) { return state.range(0) == 2 ? 10000 : 200; }

json MissionMargins(int n) {
  json m = json::array();
  // steps of 0.01 up to 200 points; more points share the margins 1.0 .. 3.0
  const double step = n <= 200 ? 0.01 : 2.0 / n;
  for (int i = 0; i < n; ++i) m.push_back(1.0 + step * i);
  return {{"kind", "mission_check"},
          {"base", {{"spacecraft", "solar_cruiser"}, {"roll_method", "trapezoid"}}},
          {"axes", {{{"path", "/margin"}, {"values", m}}}},
          {"collect", {{"tension_n", "/required_tension_n"}}},
          {"reuse", "never"}};
}

json ChildrenSweep(const benchmark::State& state) {
  const int n = SweepPoints(state);
  return state.range(0) == 1 ? MissionGeometry(n) : MissionMargins(n);
}

void BM_ChildrenThroughQueue(benchmark::State& state) {
  const int n = SweepPoints(state);
  double submit_s = 0.0, run_s = 0.0, cpu_s = 0.0, service_cpu_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    TempDb db;
    Store store(db.path());
    ServiceOptions options;
    options.workers = 2;
    JobService service(store, BuiltinKinds(), options);
    service.Start();
    state.ResumeTiming();
    const auto t0 = std::chrono::steady_clock::now();
    const json request = ChildrenSweep(state);
    const double cpu0 = ProcessCpuSeconds();
    const auto out = service.SubmitSweep(request, std::nullopt, Principal::Local());
    const std::string id = std::get<SweepSubmitResult>(out).sweep.id;
    submit_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto t1 = std::chrono::steady_clock::now();
    const double process1 = ProcessCpuSeconds(), poller1 = ThisThreadCpuSeconds();
    for (;;) {
      const auto s = service.GetSweep(id, Principal::Local());
      if (s->counts.succeeded + s->counts.failed == n) break;
      // A client polls a sweep at most every Retry-After (1 s); 20 ms keeps the end exact to ~2 %
      // of the run without the poller taking a core's share from the two workers.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    run_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    cpu_s += ProcessCpuSeconds() - cpu0;
    service_cpu_s += (ProcessCpuSeconds() - process1) - (ThisThreadCpuSeconds() - poller1);
    state.PauseTiming();
    service.Stop(1.0);
    state.ResumeTiming();
  }
  state.counters["children_per_s"] =
      benchmark::Counter(n * state.iterations(), benchmark::Counter::kIsRate);
  // The submission (validation of every point and one transaction) is in the time above; the
  // workers cannot start before it commits. Its share, to tell queue overhead from it:
  state.counters["submit_ms"] = 1000.0 * submit_s / static_cast<double>(state.iterations());
  // From the submission's commit to the last child done: the rate the raw figure below compares
  // with (it, too, starts from parsed specs).
  state.counters["queued_children_per_s"] = n * static_cast<double>(state.iterations()) / run_s;
  state.counters["cpu_ms_per_child"] =
      1000.0 * cpu_s / (n * static_cast<double>(state.iterations()));
  // The same without the benchmark's thread and the submission: the workers', the writer's and
  // the heartbeat's CPU per child from the submission's commit on. The poller's share grows with
  // the run's wall time (a loaded machine), this does not: 2000 / service_cpu_ms_per_child is the
  // rate two otherwise idle cores would give.
  state.counters["service_cpu_ms_per_child"] =
      1000.0 * service_cpu_s / (n * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ChildrenThroughQueue)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_ChildrenRawOnTwoThreads(benchmark::State& state) {
  const int n = SweepPoints(state);
  auto parsed = ParseSweepRequest(ChildrenSweep(state), BuiltinKinds(), {});
  const auto& prepared = std::get<PreparedSweep>(parsed);
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double cpu0 = ProcessCpuSeconds();
    auto rows = RunSweepLocally(prepared, BuiltinKinds(), 2);
    cpu_s += ProcessCpuSeconds() - cpu0;
    benchmark::DoNotOptimize(rows.data());
  }
  state.counters["children_per_s"] =
      benchmark::Counter(n * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_child"] =
      1000.0 * cpu_s / (n * static_cast<double>(state.iterations()));
}
BENCHMARK(BM_ChildrenRawOnTwoThreads)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// One mission_check (attitude + trapezoid roll) against a 100-point margin sweep of the same
// spacecraft on one thread, whose points share curves through the memo (target: ≤ 5× one).
void BM_OneMissionCheck(benchmark::State& state) {
  auto parsed = ParseSweepRequest(MissionMargins(1), BuiltinKinds(), {});
  const auto& prepared = std::get<PreparedSweep>(parsed);
  const JobKind* kind = BuiltinKinds().Find("mission_check");
  const json spec = json::parse(prepared.children[0].spec);
  for (auto _ : state) {
    auto out = kind->Run(spec, RunContext{});
    benchmark::DoNotOptimize(out.result);
  }
}
BENCHMARK(BM_OneMissionCheck)->Unit(benchmark::kMillisecond);

void BM_MarginSweep100OneThread(benchmark::State& state) {
  auto parsed = ParseSweepRequest(MissionMargins(100), BuiltinKinds(), {});
  const auto& prepared = std::get<PreparedSweep>(parsed);
  for (auto _ : state) {
    auto rows = RunSweepLocally(prepared, BuiltinKinds(), 1);
    benchmark::DoNotOptimize(rows.data());
  }
}
BENCHMARK(BM_MarginSweep100OneThread)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace cablessail::jobs

int main(int argc, char** argv) {
  cablessail::jobs::KeepFreedMemoryForReuse();  // as the server's main does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
