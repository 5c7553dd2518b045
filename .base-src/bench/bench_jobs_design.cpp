// design_search benchmarks: the issue-23 Solar Cruiser target (smallest passing cable radius at
// max_tension_n 100 N, attitude, roll none) through the kind, as a job runs it (bisection on the
// pass/fail flip, mission_check runs memoised by spec hash), with 1 and 2 threads.
// (Named bench_jobs_* so it links the jobs library, by the rule in CMakeLists.txt.)
// Run: build/bench_jobs_design --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "jobs/core/kind.hpp"

namespace {

using namespace cablessail::jobs;

json ScSearch(int threads) {
  json spec = json::parse(R"({"evaluate": [{"name": "sc", "kind": "mission_check",
      "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "control": "attitude",
               "roll_method": "none"}}],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.005,
                   "max": 0.05}],
    "constraints": [{"result": "/outcome", "equals": "pass"}],
    "goal": {"minimize": "r"}, "tolerance": 2e-5})");
  spec["threads"] = threads;
  return spec;
}

void BM_SolarCruiserSmallestRadius(benchmark::State& state) {
  const JobKind& kind = *BuiltinKinds().Find("design_search");
  cablessail::engine::FieldErrors errors;
  const auto spec = kind.Normalize(ScSearch(static_cast<int>(state.range(0))), errors);
  if (!spec) {
    state.SkipWithError("invalid spec");
    return;
  }
  int evaluations = 0;
  for (auto _ : state) {
    const auto outcome = kind.Run(*spec, RunContext{});
    if (!outcome.result) {
      state.SkipWithError("the search failed");
      return;
    }
    evaluations = (*outcome.result)["evaluations"];
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_SolarCruiserSmallestRadius)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
