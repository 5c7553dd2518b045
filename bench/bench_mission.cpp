// Mission check benchmarks (single thread; RunMissionCheck with defaults — ccsub, 580 strips, 21
// curve points, roots to 1e-6 N / 1e-6 deg, Ft included — and the sweep of issue 25 as
// `cablessail run sweep.json --threads 1` runs it, through the kind and its memo).
// Run: build/bench_mission --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Targets (issue 25): <= 2.5 ms per check without roll, <= 5 ms with trapezoid roll.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <variant>

#include "engine/boom/boom.hpp"
#include "engine/sail/mission.hpp"
#include "jobs/queue/service.hpp"
#include "jobs/sweep/sweep.hpp"

namespace {

using namespace cablessail::engine;
using namespace cablessail::engine::mission;
namespace jobs = cablessail::jobs;

MissionCheckSpec Spec(const char* craft, Control control, RollMethod roll) {
  MissionCheckSpec s = SpecForSpacecraft(craft);
  s.control = control;
  s.roll_method = roll;
  return s;
}

// Attitude + stabilisation, pitch/yaw only, one spacecraft.
void BM_AttitudeAndStabilization(benchmark::State& state) {
  const char* craft = state.range(0) == 0 ? "solar_cruiser" : "solar_polar_imager";
  const auto a = Spec(craft, Control::kAttitude, RollMethod::kNone);
  const auto s = Spec(craft, Control::kStabilization, RollMethod::kNone);
  for (auto _ : state) {
    auto ra = RunMissionCheck(a);
    auto rs = RunMissionCheck(s);
    benchmark::DoNotOptimize(ra.pass);
    benchmark::DoNotOptimize(rs.pass);
  }
  state.SetLabel(craft);
}
BENCHMARK(BM_AttitudeAndStabilization)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Both spacecraft, attitude + stabilisation, each with roll (trapezoid, 580 strips).
void BM_BothSpacecraftWithRoll(benchmark::State& state) {
  std::vector<MissionCheckSpec> specs;
  for (const char* craft : {"solar_cruiser", "solar_polar_imager"})
    for (auto control : {Control::kAttitude, Control::kStabilization})
      specs.push_back(Spec(craft, control, RollMethod::kTrapezoid));
  for (auto _ : state) {
    for (const auto& s : specs) {
      auto r = RunMissionCheck(s);
      benchmark::DoNotOptimize(r.pass);
    }
  }
}
BENCHMARK(BM_BothSpacecraftWithRoll)->Unit(benchmark::kMillisecond);

// One pitch/yaw torque evaluation's parts: a ccsub solve with 29 backbone samples per segment.
void BM_CcsubWithBackbone580(benchmark::State& state) {
  const auto& spec = boom::FindBoomPreset("solar_cruiser")->spec;
  boom::StaticsLoad load;
  load.tendons.push_back({boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 85});
  const auto options = StaticsOptionsFor(spec, 580);
  for (auto _ : state) {
    auto r = boom::SolveStatics(spec, load, boom::StaticsModel::kCcsub, options);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_CcsubWithBackbone580)->Unit(benchmark::kMicrosecond);

// Issue 25's sweep: Solar Cruiser attitude at 60 boom lengths (20 ... 49.5 m), roll trapezoid
// (arg 1) or none (arg 0): the request parsed and every child validated, then run in this process
// on one thread with the sweep's memo, as `cablessail run sweep.json --threads 1` does.
// per_check: the time per child (CPU; wall time in the /real_time runs).
jobs::json BoomLengthSweep(bool roll) {
  return {{"kind", "mission_check"},
          {"base",
           {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", jobs::json::object()}}},
            {"control", "attitude"},
            {"boom_length", "given"},
            {"roll_method", roll ? "trapezoid" : "none"}}},
          {"axes",
           {{{"path", "/spacecraft/boom/length_m"},
             {"range", {{"from", 20}, {"to", 49.5}, {"points", 60}}}}}},
          {"collect",
           {{"outcome", "/outcome"},
            {"tension_n", "/required_tension_n"},
            {"stroke_m", "/cable_displacement_m"},
            {"twist_deg", "/required_twist_deg"},
            {"deflection_m", "/boom_displacement_m"}}}};
}

void BM_SweepBoomLength60(benchmark::State& state) {
  const auto request = BoomLengthSweep(state.range(0) == 1);
  const auto& kinds = jobs::BuiltinKinds();
  std::size_t points = 0;
  for (auto _ : state) {
    // Each sweep starts from memory given back to the system, as a fresh `cablessail run` does
    // (else it reuses the freed heap of the one before, and what the sweep keeps costs nothing).
    state.PauseTiming();
    malloc_trim(0);
    state.ResumeTiming();
    auto parsed = jobs::ParseSweepRequest(request, kinds, {});
    const auto& prepared = std::get<jobs::PreparedSweep>(parsed);
    auto rows = jobs::RunSweepLocally(prepared, kinds, 1);
    points = rows.size();
    benchmark::DoNotOptimize(rows.data());
  }
  state.counters["per_check"] = benchmark::Counter(
      static_cast<double>(points),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 1 ? "roll trapezoid" : "roll none");
}
BENCHMARK(BM_SweepBoomLength60)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SweepBoomLength60)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  cablessail::jobs::KeepFreedMemoryForReuse();  // as the cablessail binary's main does
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
