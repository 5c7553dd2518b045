// Neural-network forward kinematics (thesis §3.4, issue 6 target: 3×100 ReLU network, 100,000
// samples, 50 epochs <= 60 s on 2 cores). Data generation and training are timed separately;
// the threads come from jobs/core/thread_team.hpp as in the nn_fk kind. Run:
//   build/bench_nn --benchmark_filter=Target
//   build/bench_nn --benchmark_filter=Epoch    (one epoch, 1 and 2 threads)
//   build/bench_nn --benchmark_filter=Infer    (inference of the 3×100 network on one thread,
//                                               poses/s as items_per_second; target >= 1e6)
#include <benchmark/benchmark.h>

#include <chrono>

#include "engine/boom/boom.hpp"
#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/fk_training.hpp"
#include "engine/nn/infer.hpp"
#include "engine/nn/mlp.hpp"
#include "jobs/core/thread_team.hpp"

namespace {

using namespace cablessail::engine;
using MatF = nn::Mlp<float>::Matrix;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

struct Data {
  MatF x_train, r_train, x_val, r_val;
};

Data Split(const nn::FkDataset& d, int validation) {
  const auto in = nn::Standardizer::Fit(d.inputs.leftCols(d.inputs.cols() - validation));
  const auto out = nn::Standardizer::Fit(d.outputs.leftCols(d.outputs.cols() - validation));
  const Eigen::MatrixXd xs = in.Apply(d.inputs), rs = out.Apply(d.outputs);
  const auto n = d.inputs.cols() - validation;
  return {xs.leftCols(n).cast<float>(), rs.leftCols(n).cast<float>(),
          xs.rightCols(validation).cast<float>(), rs.rightCols(validation).cast<float>()};
}

nn::FkDataset Generate(int samples, cablessail::jobs::ThreadTeam& team) {
  nn::FkDatasetOptions o;
  o.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  o.model = boom::StaticsModel::kCcsub;
  o.samples = samples;
  o.seed = 1;
  return nn::GenerateFkDataset(o, team.AsParallelFor());
}

nn::TrainOptions Options(int epochs, int threads) {
  nn::TrainOptions o;
  o.epochs = epochs;
  o.batch_size = 128;
  o.learning_rate = 1e-4;
  o.optimizer = nn::Optimizer::kSgd;
  o.seed = 1;
  o.shards = threads;
  return o;
}

// The target: generate 100,000 ccsub samples (90 % train), train 3×100 for 50 epochs.
void BM_NnFkTarget100kSamples3x100_50Epochs(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    cablessail::jobs::ThreadTeam team(threads);
    auto t0 = std::chrono::steady_clock::now();
    const auto data = Generate(100000, team);
    const double generation_s = Seconds(t0);
    const Data d = Split(data, 10000);
    nn::Mlp<float> net({4, 100, 100, 100, 7});
    net.Initialize(1);
    t0 = std::chrono::steady_clock::now();
    const auto report = nn::Train(net, d.x_train, d.r_train, &d.x_val, &d.r_val,
                                  Options(50, threads), team.AsParallelFor());
    const double training_s = Seconds(t0);
    state.counters["generation_s"] = generation_s;
    state.counters["training_s"] = training_s;
    state.counters["total_s"] = generation_s + training_s;
    state.counters["unconverged"] = data.unconverged;
    state.counters["train_loss_first"] = report.training_loss.front();
    state.counters["train_loss_last"] = report.training_loss.back();
    state.counters["val_loss_last"] = report.validation_loss.back();
  }
}
BENCHMARK(BM_NnFkTarget100kSamples3x100_50Epochs)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

void BM_NnFkDataGeneration(benchmark::State& state) {
  cablessail::jobs::ThreadTeam team(static_cast<int>(state.range(1)));
  for (auto _ : state) {
    auto d = Generate(static_cast<int>(state.range(0)), team);
    benchmark::DoNotOptimize(d.outputs.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NnFkDataGeneration)
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One epoch over 90,000 samples of the 3×100 network.
void BM_NnEpoch3x100(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  MatF x = MatF::Random(4, 90000), r = MatF::Random(7, 90000);
  cablessail::jobs::ThreadTeam team(threads);
  nn::Mlp<float> net({4, 100, 100, 100, 7});
  net.Initialize(1);
  for (auto _ : state) {
    auto report = nn::Train(net, x, r, nullptr, nullptr, Options(1, threads), team.AsParallelFor());
    benchmark::DoNotOptimize(report.training_loss.data());
  }
  state.SetItemsProcessed(state.iterations() * 90000);
}
BENCHMARK(BM_NnEpoch3x100)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Inference of the 3×100 network (4 → 100 → 100 → 100 → 7, as the nn_fk kind trains it for the
// thesis' chapter 3) on one thread, over a batch of 65,536 standardised poses.
constexpr int kInferPoses = 65536;

nn::Mlp<float> Net3x100() {
  nn::Mlp<float> net({4, 100, 100, 100, 7});
  net.Initialize(1);
  return net;
}

// Before: the training pass (Eigen products) called on one pose at a time.
void BM_NnInferPerPose3x100(benchmark::State& state) {
  const auto net = Net3x100();
  const MatF x = MatF::Random(4, kInferPoses);
  nn::Mlp<float>::Workspace ws;
  MatF y;
  for (auto _ : state) {
    for (int t = 0; t < kInferPoses; ++t) {
      net.Forward(x.col(t), y, ws);
      benchmark::DoNotOptimize(y.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kInferPoses);
}
BENCHMARK(BM_NnInferPerPose3x100)->Unit(benchmark::kMillisecond)->UseRealTime();

// The training pass on blocks of nn::kEvalBlock poses (matrix-matrix products).
void BM_NnInferEigenBlocks3x100(benchmark::State& state) {
  const auto net = Net3x100();
  const MatF x = MatF::Random(4, kInferPoses);
  nn::Mlp<float>::Workspace ws;
  MatF y;
  for (auto _ : state) {
    for (int t = 0; t < kInferPoses; t += nn::kEvalBlock) {
      net.Forward(x.middleCols(t, nn::kEvalBlock), y, ws);
      benchmark::DoNotOptimize(y.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kInferPoses);
}
BENCHMARK(BM_NnInferEigenBlocks3x100)->Unit(benchmark::kMillisecond)->UseRealTime();

// After: the evaluation pass (engine/nn/infer.hpp) that MeanLoss, Predict and the predict
// endpoint share, through nn::Predict on one thread.
void BM_NnInferBatch3x100(benchmark::State& state) {
  const auto net = Net3x100();
  const MatF x = MatF::Random(4, kInferPoses);
  for (auto _ : state) {
    const MatF y = nn::Predict(net, x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * kInferPoses);
}
BENCHMARK(BM_NnInferBatch3x100)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same pass forced onto 16-byte vectors (SSE2: what a processor without AVX2 runs).
void BM_NnInferBatchSse2Only3x100(benchmark::State& state) {
  const auto net = Net3x100();
  const MatF x = MatF::Random(4, kInferPoses);
  MatF y;
  for (auto _ : state) {
    for (int t = 0; t < kInferPoses; t += nn::kEvalBlock) {
      nn::Evaluate(net, x.middleCols(t, nn::kEvalBlock), y, nn::InferPath::kNarrow);
      benchmark::DoNotOptimize(y.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * kInferPoses);
}
BENCHMARK(BM_NnInferBatchSse2Only3x100)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole SI path of a prediction: standardise (double), evaluate (float), un-standardise.
void BM_NnInferSiBatch3x100(benchmark::State& state) {
  nn::RegressionNetwork model{Net3x100(), {}, {}, {}, {}, {}, {}};
  const Eigen::MatrixXd x = Eigen::MatrixXd::Random(4, kInferPoses);
  model.input = nn::Standardizer::Fit(x);
  model.output = nn::Standardizer::Fit(Eigen::MatrixXd::Random(7, 100));
  for (auto _ : state) {
    const Eigen::MatrixXd y = model.Predict(x);
    benchmark::DoNotOptimize(y.data());
  }
  state.SetItemsProcessed(state.iterations() * kInferPoses);
}
BENCHMARK(BM_NnInferSiBatch3x100)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
