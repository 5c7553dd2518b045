// design_search benchmarks: the four targets of issue 23 through the kind, as a job runs them
// (RunContext as the worker gives it, less the store): the smallest passing Solar Cruiser cable
// radius (bisection on the pass/fail flip; 1 and 2 threads), the shortest Solar Polar Imager
// boom over length x radius with T <= 80 N (COBYLA), FORM on the Solar Cruiser radius (HL-RF)
// and both craft at once. Counters: evaluations (distinct design points) and runs (mission_check
// runs) per search; the time is the wall time of one search (real time: the kind runs its
// evaluations on its own threads). The requests are docs/design_search.md's.
// Run: build/bench_design_search --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "jobs/core/kind.hpp"

namespace {

using namespace cablessail::jobs;

const char* kSc = R"({"name": "sc", "kind": "mission_check",
    "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "control": "attitude",
             "roll_method": "none"}})";
const char* kSpi = R"({"name": "spi", "kind": "mission_check",
    "base": {"spacecraft": {"preset": "solar_polar_imager", "boom": {}}, "control": "attitude",
             "roll_method": "none"}})";

json RadiusSearch(const std::string& evaluate, int threads) {
  json spec = json::parse(R"({"evaluate": [)" + evaluate + R"(],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.005,
                   "max": 0.05}],
    "constraints": [{"result": "/outcome", "equals": "pass"}],
    "goal": {"minimize": "r"}, "tolerance": 2e-5})");
  spec["threads"] = threads;
  return spec;
}

json SpiBoom() {
  return json::parse(R"({"evaluate": [{"name": "spi", "kind": "mission_check",
      "base": {"spacecraft": {"preset": "solar_polar_imager", "boom": {}},
               "boom_length": "given", "control": "attitude", "roll_method": "none"}}],
    "variables": [{"name": "L", "path": "/spacecraft/boom/length_m", "min": 30, "max": 80},
                  {"name": "r", "path": "/spacecraft/boom/cable_radius_m", "min": 0.01,
                   "max": 0.04}],
    "constraints": [{"result": "/outcome", "equals": "pass"},
                    {"result": "/required_tension_n", "max": 80}],
    "goal": {"minimize": "L"}, "max_evaluations": 150})");
}

json ScForm() {
  return json::parse(R"({"evaluate": [{"name": "sc", "kind": "mission_check",
      "base": {"spacecraft": {"preset": "solar_cruiser", "boom": {}}, "control": "attitude",
               "roll_method": "none", "max_tension_n": 200}}],
    "variables": [{"name": "r", "path": "/spacecraft/boom/cable_radius_m",
                   "distribution": "normal", "mean": 0.02, "sd": 0.002}],
    "constraints": [{"result": "/required_tension_n", "max": 95}],
    "goal": {"reliability": "form"}})");
}

void RunSearch(benchmark::State& state, const json& request) {
  const JobKind& kind = *BuiltinKinds().Find("design_search");
  cablessail::engine::FieldErrors errors;
  const auto spec = kind.Normalize(request, errors);
  if (!spec) {
    state.SkipWithError(("invalid spec: " + errors[0].path + " " + errors[0].message).c_str());
    return;
  }
  int evaluations = 0, runs = 0;
  for (auto _ : state) {
    // A fresh context each time: no mission memo carried from one search to the next.
    const auto outcome = kind.Run(*spec, RunContext{});
    if (!outcome.result) {
      state.SkipWithError("the search failed");
      return;
    }
    evaluations = (*outcome.result)["evaluations"];
    runs = (*outcome.result)["runs"];
  }
  state.counters["evaluations"] = evaluations;
  state.counters["runs"] = runs;
}

void BM_ScSmallestRadius(benchmark::State& state) {
  RunSearch(state, RadiusSearch(kSc, static_cast<int>(state.range(0))));
}
BENCHMARK(BM_ScSmallestRadius)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SpiShortestBoom(benchmark::State& state) { RunSearch(state, SpiBoom()); }
BENCHMARK(BM_SpiShortestBoom)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ScForm(benchmark::State& state) { RunSearch(state, ScForm()); }
BENCHMARK(BM_ScForm)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BothCraftSmallestRadius(benchmark::State& state) {
  RunSearch(state, RadiusSearch(std::string(kSc) + ", " + kSpi, 2));
}
BENCHMARK(BM_BothCraftSmallestRadius)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
