// 15 s of simulated position control: continuous-time ODrive cascade (thesis gains), Eq 5.42 load,
// set point 2.4711 rad, D6374 with the geometric winch inertia. Single thread.
#include <benchmark/benchmark.h>

#include "engine/motor/motor_sim.hpp"

namespace m = cablessail::engine::motor;

static void BM_MotorPosition15s(benchmark::State& state) {
  m::MotorRunSpec spec;
  spec.mode = m::MotorMode::kPosition;
  spec.setpoint.position_rad = 2.4711;
  spec.duration_s = 15.0;
  spec.output_dt_s = 0.01;
  long steps = 0;
  for (auto _ : state) {
    m::MotorRunResult r = m::RunMotor(spec);
    steps = r.summary.steps;
    benchmark::DoNotOptimize(r.summary.final_position_rad);
  }
  state.counters["steps"] = static_cast<double>(steps);
}
BENCHMARK(BM_MotorPosition15s)->Unit(benchmark::kMillisecond);

static void BM_MotorPosition15sDiscrete(benchmark::State& state) {
  m::MotorRunSpec spec;
  spec.mode = m::MotorMode::kPosition;
  spec.setpoint.position_rad = 2.4711;
  spec.controller.timing = m::ControlTiming::kOdriveDiscrete;
  for (auto _ : state) {
    m::MotorRunResult r = m::RunMotor(spec);
    benchmark::DoNotOptimize(r.summary.final_position_rad);
  }
}
BENCHMARK(BM_MotorPosition15sDiscrete)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
