// Mission check benchmarks (single thread, engine only: RunMissionCheck with defaults — ccsub, 580
// strips, 21 curve points, Brent to 1e-6 N / 1e-6 deg, Ft included).
// Run: build/bench_mission --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Targets: one spacecraft, attitude + stabilisation, all pitch/yaw cases <= 100 ms; both
// spacecraft with roll (trapezoid) <= 300 ms.
#include <benchmark/benchmark.h>

#include "engine/boom/boom.hpp"
#include "engine/sail/mission.hpp"

namespace {

using namespace cablessail::engine;
using namespace cablessail::engine::mission;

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

}  // namespace

BENCHMARK_MAIN();
