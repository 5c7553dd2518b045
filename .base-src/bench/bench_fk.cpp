// Forward-kinematics estimator benchmarks (single thread), the issue 6 targets:
//   fk_poly ccsub 341 Chebyshev nodes + 2 x 500 validation solves  <= 150 ms
//   assumed_modes 15 s transient with 10 modes                       <= 100 ms
//   prototype_compare                                                <= 1 s
// Run: build/bench_fk --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "engine/boom/boom.hpp"
#include "engine/fk/fk_poly.hpp"
#include "engine/modes/assumed_modes.hpp"
#include "engine/prototype/prototype_compare.hpp"

namespace {

using namespace cablessail::engine;

void BM_FkPolyCcsub341Plus1000(benchmark::State& state) {
  fk::FkPolySpec spec;
  spec.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  spec.nodes = {Spacing::kChebyshev};
  for (auto _ : state) {
    auto r = fk::RunFkPoly(spec);
    if (!r.verdict.converged) state.SkipWithError(r.verdict.message.c_str());
    benchmark::DoNotOptimize(r.fits.data());
  }
}
BENCHMARK(BM_FkPolyCcsub341Plus1000)->Unit(benchmark::kMillisecond);

// Both node sets (the thesis' Tables 3.1-3.7 in one job): 682 + 1000 solves.
void BM_FkPolyCcsubBothNodeSets(benchmark::State& state) {
  fk::FkPolySpec spec;
  spec.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  for (auto _ : state) {
    auto r = fk::RunFkPoly(spec);
    benchmark::DoNotOptimize(r.fits.data());
  }
}
BENCHMARK(BM_FkPolyCcsubBothNodeSets)->Unit(benchmark::kMillisecond);

// 15 s step transient with 10 modes, the whole engine path of the kind (model, transient with
// fine grid, envelope). Polycarbonate rod with ζ = 0.02: the fastest mode (~3.5e3 rad/s) sets a
// fine grid of ~1.7e5 steps, the worst case of the presets.
void BM_AssumedModes10Modes15s(benchmark::State& state) {
  const auto& b = boom::FindBoomPreset("polycarbonate_rod_3ft")->spec;
  const modes::BeamSpec beam{b.length_m, b.material.youngs_modulus_pa * b.section.i_yy_m4,
                             b.material.density_kg_m3 * b.section.area_m2};
  modes::TransientSpec spec;
  spec.duration_s = 15.0;
  for (auto _ : state) {
    const auto m = modes::BuildModalModel(beam, 10, {modes::DampingModel::kModalRatios, 0, {0.02}});
    const auto f = modes::GeneralizedForce(m, modes::TendonLoad::kTipMoment, 2.0, b.cable_radius_m);
    auto r = modes::SimulateStep(m, f, spec);
    benchmark::DoNotOptimize(r.envelope.b);
    state.counters["fine_steps"] = r.fine_steps;
  }
}
BENCHMARK(BM_AssumedModes10Modes15s)->Unit(benchmark::kMillisecond);

// The thesis' case: Solar Cruiser (ρA 0.5837 kg/m assumed), D = 7e3 I, 10 modes, 15 s.
void BM_AssumedModesSolarCruiserThesisDamping(benchmark::State& state) {
  const auto& b = boom::FindBoomPreset("solar_cruiser")->spec;
  const modes::BeamSpec beam{b.length_m, b.material.youngs_modulus_pa * b.section.i_yy_m4, 0.5837};
  for (auto _ : state) {
    const auto m = modes::BuildModalModel(beam, 10, {});
    const auto f = modes::GeneralizedForce(m, modes::TendonLoad::kTipMoment, 2.0, b.cable_radius_m);
    auto r = modes::SimulateStep(m, f, {});
    benchmark::DoNotOptimize(r.envelope.b);
  }
}
BENCHMARK(BM_AssumedModesSolarCruiserThesisDamping)->Unit(benchmark::kMillisecond);

// The kind's default run on the polycarbonate rod: 801-node sweep, 8 set points, 8 measured
// torques, 8 stretch points and the elastic cable law (each a root find on the model).
void BM_PrototypeCompareRod(benchmark::State& state) {
  const auto data = *prototype::FindPrototypeData("polycarbonate_rod_3ft");
  prototype::CompareSpec spec;
  spec.boom = boom::FindBoomPreset("polycarbonate_rod_3ft")->spec;
  spec.sweep_max_tension_n = data.thesis_sweep_max_tension_n;
  spec.cable_free_length_m = spec.boom.length_m;
  spec.measured = data.measured;
  for (auto _ : state) {
    auto r = prototype::RunPrototypeCompare(spec);
    benchmark::DoNotOptimize(r.elastic.compliance_m_per_n);
    state.counters["solves"] = r.solves;
  }
}
BENCHMARK(BM_PrototypeCompareRod)->Unit(benchmark::kMillisecond);

// The 1 m tape: the sweep range has to grow past the thesis' 2500 N (re-sweeps).
void BM_PrototypeCompareTape1m(benchmark::State& state) {
  prototype::CompareSpec spec;
  spec.boom = boom::FindBoomPreset("tape_trac_1m")->spec;
  spec.sweep_max_tension_n = 2500.0;
  for (auto _ : state) {
    auto r = prototype::RunPrototypeCompare(spec);
    benchmark::DoNotOptimize(r.sweep_max_tension_n);
    state.counters["solves"] = r.solves;
  }
}
BENCHMARK(BM_PrototypeCompareTape1m)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
