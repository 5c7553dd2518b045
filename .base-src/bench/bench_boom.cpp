// Boom statics benchmarks (single thread). Run: build/bench_boom --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "engine/boom/boom.hpp"
#include "engine/boom/statics.hpp"

namespace {

using namespace cablessail::engine::boom;

StaticsLoad Direct(double tension_n) {
  StaticsLoad load;
  load.tendons.push_back({TendonRouting::kDirect, 0.0, 0.0, Handedness::kRight, tension_n});
  return load;
}

void BM_CcsubSolarCruiser20Disks(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  const StaticsLoad load = Direct(85.0);
  for (auto _ : state) {
    StaticsResult r = SolveStatics(spec, load, StaticsModel::kCcsub);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_CcsubSolarCruiser20Disks)->Unit(benchmark::kMicrosecond);

void BM_CosseratSolarCruiser(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  const StaticsLoad load = Direct(85.0);
  for (auto _ : state) {
    StaticsResult r = SolveStatics(spec, load, StaticsModel::kCosserat);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_CosseratSolarCruiser)->Unit(benchmark::kMicrosecond);

// Cosserat with a tip force and gravity on the polycarbonate rod: needs shooting.
void BM_CosseratTipForceGravityShooting(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("polycarbonate_rod_3ft")->spec;
  StaticsLoad load = Direct(100.0);
  load.tip_force_n = Eigen::Vector3d(0.5, 1.0, 0.0);
  load.gravity_m_s2 = Eigen::Vector3d(-9.81, 0, 0);
  for (auto _ : state) {
    StaticsResult r = SolveStatics(spec, load, StaticsModel::kCosserat);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_CosseratTipForceGravityShooting)->Unit(benchmark::kMicrosecond);

void BM_Prb20Subsegments(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  const StaticsLoad load = Direct(85.0);
  StaticsOptions options;
  options.prb_joints_per_subsegment = static_cast<int>(state.range(0));
  for (auto _ : state) {
    StaticsResult r = SolveStatics(spec, load, StaticsModel::kPrb, options);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_Prb20Subsegments)->Arg(1)->Arg(3)->Arg(5)->Unit(benchmark::kMicrosecond);

// prb with the tendon straight from disk to disk (block-diagonal Jacobian plus the stability
// check of that routing), 3 joints per subsegment.
void BM_Prb20SubsegmentsDisksOnly(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  const StaticsLoad load = Direct(85.0);
  StaticsOptions options;
  options.prb_routing = PrbRouting::kDisksOnly;
  for (auto _ : state) {
    StaticsResult r = SolveStatics(spec, load, StaticsModel::kPrb, options);
    benchmark::DoNotOptimize(r.tip.position_m);
  }
}
BENCHMARK(BM_Prb20SubsegmentsDisksOnly)->Unit(benchmark::kMicrosecond);

// 341-point tension sweep 0-85 N with warm start (thesis ch. 3 sweep).
void BM_CcsubSweep341Warm(benchmark::State& state) {
  const BoomSpec& spec = FindBoomPreset("solar_cruiser")->spec;
  for (auto _ : state) {
    StaticsResult previous;
    bool have = false;
    for (int i = 0; i < 341; ++i) {
      StaticsResult r = SolveStatics(spec, Direct(85.0 * i / 340.0), StaticsModel::kCcsub, {},
                                     have ? &previous : nullptr);
      previous = std::move(r);
      have = true;
    }
    benchmark::DoNotOptimize(previous.tip.position_m);
  }
}
BENCHMARK(BM_CcsubSweep341Warm)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
