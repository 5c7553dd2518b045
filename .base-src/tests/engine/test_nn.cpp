// Neural network engine (thesis §3.4): gradients against finite differences, sharded gradients,
// training behaviour, reproducibility, scaling, and the forward-kinematics data set.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>

#include "engine/boom/boom.hpp"
#include "engine/nn/fk_dataset.hpp"
#include "engine/nn/mlp.hpp"

namespace cablessail::engine::nn {
namespace {

using MatD = Mlp<double>::Matrix;
using VecD = Mlp<double>::Vector;
using MatF = Mlp<float>::Matrix;

MatD RandomMatrix(int rows, int cols, std::uint64_t seed) {
  Random rng(seed);
  MatD m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = 2.0 * rng.Uniform() - 1.0;
  return m;
}

// A ParallelFor on real threads, as the jobs layer injects it (test code may use threads).
void ThreadedFor(int count, const std::function<void(int)>& body) {
  std::vector<std::thread> threads;
  for (int i = 1; i < count; ++i) threads.emplace_back(body, i);
  if (count > 0) body(0);
  for (auto& t : threads) t.join();
}

TEST(NnRandom, IsSeededAndPlatformIndependentInItsMapping) {
  Random a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    const double u = a.Uniform();
    EXPECT_EQ(u, b.Uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
  EXPECT_NE(Random(42).Uniform(), c.Uniform());
  // Normal draws: mean ~0, variance ~1 over many samples.
  Random r(7);
  double s = 0, s2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double z = r.Normal();
    s += z;
    s2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
  std::vector<int> v = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  Random(3).Shuffle(v);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  EXPECT_NE(v, sorted);
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(1, 1));
  EXPECT_NE(DeriveSeed(1, 0), DeriveSeed(2, 0));
}

TEST(NnMlp, HeInitialisationHasTheVarianceOfItsFanIn) {
  Mlp<double> net({50, 200, 3});
  net.Initialize(11);
  const auto w0 = net.Weight(0);
  EXPECT_NEAR(w0.squaredNorm() / w0.size(), 2.0 / 50, 0.004);
  const auto w1 = net.Weight(1);
  EXPECT_NEAR(w1.squaredNorm() / w1.size(), 1.0 / 200, 0.002);
  EXPECT_EQ(net.Bias(0).norm(), 0.0);
  EXPECT_EQ(net.parameters().size(), 50 * 200 + 200 + 200 * 3 + 3);
}

TEST(NnMlp, ForwardIsReluLayersThenLinear) {
  Mlp<double> net({2, 2, 1});
  auto& p = net.parameters();
  // W0 = [[1, -1], [2, 0]] (column-major), b0 = [0, -1]; W1 = [1, -3], b1 = 0.5.
  p << 1, 2, -1, 0, 0, -1, 1, -3, 0.5;
  MatD x(2, 2);
  x << 1.0, -1.0, 2.0, 0.5;  // columns (1, 2) and (-1, 0.5)
  MatD y;
  Mlp<double>::Workspace ws;
  net.Forward(x, y, ws);
  // (1, 2): z0 = (1 - 2, 2 - 1) = (-1, 1) → relu (0, 1) → 0 - 3 + 0.5 = -2.5
  // (-1, 0.5): z0 = (-1.5, -3) → (0, 0) → 0.5
  EXPECT_DOUBLE_EQ(y(0, 0), -2.5);
  EXPECT_DOUBLE_EQ(y(0, 1), 0.5);
}

TEST(NnMlp, GradientMatchesCentralFiniteDifferences) {
  Mlp<double> net({3, 6, 5, 2});
  net.Initialize(5);
  // Non-zero biases so every parameter's derivative is exercised.
  Random rng(9);
  for (int i = 0; i < net.parameters().size(); ++i) net.parameters()(i) += 0.1 * rng.Normal();
  const MatD x = RandomMatrix(3, 9, 1), r = RandomMatrix(2, 9, 2);
  Mlp<double>::Workspace ws;
  VecD grad = VecD::Zero(net.parameters().size());
  const double loss = net.LossAndGradient(x, r, grad, ws);
  EXPECT_GT(loss, 0.0);
  const double h = 1e-6;
  int checked = 0;
  for (int i = 0; i < net.parameters().size(); ++i) {
    const double saved = net.parameters()(i);
    VecD scratch = VecD::Zero(net.parameters().size());
    net.parameters()(i) = saved + h;
    const double up = net.LossAndGradient(x, r, scratch, ws);
    net.parameters()(i) = saved - h;
    const double down = net.LossAndGradient(x, r, scratch, ws);
    net.parameters()(i) = saved;
    const double fd = (up - down) / (2 * h);
    EXPECT_NEAR(grad(i), fd, 1e-7 * std::max(1.0, std::abs(fd))) << "parameter " << i;
    ++checked;
  }
  EXPECT_EQ(checked, 3 * 6 + 6 + 6 * 5 + 5 + 5 * 2 + 2);
}

TEST(NnMlp, FloatGradientAgreesWithDoubleToFloatPrecision) {
  Mlp<double> d({4, 16, 16, 7});
  d.Initialize(21);
  Mlp<float> f({4, 16, 16, 7});
  f.parameters() = d.parameters().cast<float>();
  const MatD x = RandomMatrix(4, 32, 3), r = RandomMatrix(7, 32, 4);
  Mlp<double>::Workspace wd;
  Mlp<float>::Workspace wf;
  VecD gd = VecD::Zero(d.parameters().size());
  Mlp<float>::Vector gf = Mlp<float>::Vector::Zero(f.parameters().size());
  const double ld = d.LossAndGradient(x, r, gd, wd);
  const double lf = f.LossAndGradient(x.cast<float>(), r.cast<float>(), gf, wf);
  EXPECT_NEAR(lf, ld, 1e-5 * ld);
  EXPECT_LT((gf.cast<double>() - gd).norm(), 1e-5 * gd.norm());
}

TEST(NnMlp, ShardedGradientEqualsUnshardedToRounding) {
  Mlp<double> net({4, 10, 10, 3});
  net.Initialize(8);
  const MatD x = RandomMatrix(4, 37, 5), r = RandomMatrix(3, 37, 6);
  Mlp<double>::Workspace ws;
  VecD whole = VecD::Zero(net.parameters().size());
  const double loss_whole = net.LossAndGradient(x, r, whole, ws);
  // Uneven shards 0..11, 12..29, 30..36, summed in order.
  VecD sum = VecD::Zero(net.parameters().size());
  double loss_sum = 0.0;
  const int cuts[] = {0, 12, 30, 37};
  for (int s = 0; s < 3; ++s) {
    VecD part = VecD::Zero(net.parameters().size());
    Mlp<double>::Workspace w;
    loss_sum += net.LossAndGradient(x.middleCols(cuts[s], cuts[s + 1] - cuts[s]),
                                    r.middleCols(cuts[s], cuts[s + 1] - cuts[s]), part, w);
    sum += part;
  }
  EXPECT_NEAR(loss_sum, loss_whole, 1e-12 * loss_whole);
  EXPECT_LT((sum - whole).lpNorm<Eigen::Infinity>(), 1e-12 * whole.lpNorm<Eigen::Infinity>());
  EXPECT_GT(whole.norm(), 0.0);
}

// y = sin(x1) + 0.5·x2² on [-1.5, 1.5]², standardised.
void KnownFunction(int n, std::uint64_t seed, MatF& x, MatF& r) {
  Random rng(seed);
  x.resize(2, n);
  r.resize(1, n);
  for (int i = 0; i < n; ++i) {
    const double a = 3.0 * rng.Uniform() - 1.5, b = 3.0 * rng.Uniform() - 1.5;
    x(0, i) = static_cast<float>(a);
    x(1, i) = static_cast<float>(b);
    r(0, i) = static_cast<float>(std::sin(a) + 0.5 * b * b);
  }
}

TEST(NnTrain, SgdLossDecreases) {
  MatF x, r;
  KnownFunction(512, 1, x, r);
  Mlp<float> net({2, 20, 20, 1});
  net.Initialize(3);
  TrainOptions o;
  o.epochs = 20;
  o.batch_size = 32;
  o.learning_rate = 1e-2;
  o.optimizer = Optimizer::kSgd;
  const auto report = Train(net, x, r, &x, &r, o);
  ASSERT_TRUE(report.finite) << report.message;
  ASSERT_EQ(report.training_loss.size(), 20u);
  ASSERT_EQ(report.validation_loss.size(), 20u);
  EXPECT_LT(report.training_loss.back(), 0.5 * report.training_loss.front());
  EXPECT_LT(report.validation_loss.back(), report.validation_loss.front());
}

TEST(NnTrain, TinyNetFitsAKnownFunctionWithAdam) {
  MatF x, r, xv, rv;
  KnownFunction(2000, 1, x, r);
  KnownFunction(500, 2, xv, rv);
  Mlp<float> net({2, 32, 32, 1});
  net.Initialize(4);
  TrainOptions o;
  o.epochs = 60;
  o.batch_size = 32;
  o.learning_rate = 3e-3;
  o.optimizer = Optimizer::kAdam;
  o.seed = 5;
  const auto report = Train(net, x, r, &xv, &rv, o);
  ASSERT_TRUE(report.finite) << report.message;
  // The function spans about [-1, 2.1]; a fit within 0.05 RMS on unseen points.
  const double rmse = std::sqrt(2.0 * report.validation_loss.back());
  EXPECT_LT(rmse, 0.05);
  const MatF y = Predict(net, xv);
  EXPECT_NEAR(std::sqrt((y - rv).squaredNorm() / rv.cols()), rmse, 1e-4);
}

TEST(NnTrain, SameSeedGivesIdenticalWeightsAndShardsUseTheInjectedParallelFor) {
  MatF x, r;
  KnownFunction(300, 7, x, r);
  auto run = [&](std::uint64_t seed, int shards, const ParallelFor& pf) {
    Mlp<float> net({2, 16, 16, 1});
    net.Initialize(seed);
    TrainOptions o;
    o.epochs = 3;
    o.batch_size = 40;
    o.learning_rate = 1e-3;
    o.optimizer = Optimizer::kAdam;
    o.seed = seed;
    o.shards = shards;
    Train(net, x, r, &x, &r, o, pf);
    return Mlp<float>::Vector(net.parameters());
  };
  const auto a = run(1, 2, SequentialFor);
  const auto b = run(1, 2, ThreadedFor);
  const auto c = run(2, 2, ThreadedFor);
  EXPECT_EQ(a, b);  // bitwise: fixed summation order whatever runs the shards
  EXPECT_NE(a, c);
  // A different shard count sums in a different order: equal to rounding, not bitwise.
  const auto d = run(1, 1, SequentialFor);
  EXPECT_LT((a - d).lpNorm<Eigen::Infinity>(), 1e-3);
  int calls = 0;
  const ParallelFor counting = [&](int count, const std::function<void(int)>& body) {
    ++calls;
    SequentialFor(count, body);
  };
  run(1, 2, counting);
  EXPECT_GT(calls, 3 * 8);  // per mini-batch (8 per epoch) plus validation blocks
}

TEST(NnTrain, AClearedOutputRowForAConstantTargetStaysZero) {
  MatF x, r1;
  KnownFunction(200, 7, x, r1);
  MatF r(2, r1.cols());
  r.row(0) = r1.row(0);
  r.row(1).setZero();  // a constant output, standardised
  Mlp<float> net({2, 8, 8, 2});
  net.Initialize(1);
  net.ClearOutputRow(1);
  TrainOptions o;
  o.epochs = 5;
  o.batch_size = 16;
  o.learning_rate = 1e-2;
  o.optimizer = Optimizer::kAdam;
  Train(net, x, r, nullptr, nullptr, o);
  EXPECT_EQ(net.Weight(2).row(1).norm(), 0.0f);
  EXPECT_EQ(net.Bias(2)(1), 0.0f);
  EXPECT_GT(net.Weight(2).row(0).norm(), 0.0f);
  EXPECT_EQ(Predict(net, x).row(1).norm(), 0.0f);
}

TEST(NnTrain, ProgressCanCancelWithinAFewMiniBatches) {
  MatF x, r;
  KnownFunction(1000, 7, x, r);
  Mlp<float> net({2, 8, 1});
  net.Initialize(1);
  TrainOptions o;
  o.epochs = 100;
  o.batch_size = 10;
  o.batches_per_progress = 4;
  int calls = 0;
  EXPECT_THROW(
      Train(net, x, r, nullptr, nullptr, o, SequentialFor, [&](double) { return ++calls < 3; }),
      Cancelled);
  EXPECT_EQ(calls, 3);
}

TEST(NnTrain, DivergenceIsReportedNotHidden) {
  MatF x, r;
  KnownFunction(200, 7, x, r);
  r *= 1e3f;
  Mlp<float> net({2, 16, 1});
  net.Initialize(1);
  TrainOptions o;
  o.epochs = 50;
  o.learning_rate = 10.0;
  o.batch_size = 20;
  const auto report = Train(net, x, r, nullptr, nullptr, o);
  EXPECT_FALSE(report.finite);
  EXPECT_NE(report.message.find("non-finite"), std::string::npos);
}

TEST(NnTrain, RejectsBadOptions) {
  TrainOptions o;
  o.epochs = 0;
  o.batch_size = 0;
  o.learning_rate = -1;
  const auto e = o.Validate();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].path, "/epochs");
  EXPECT_EQ(e[1].path, "/batch_size");
  EXPECT_EQ(e[2].path, "/learning_rate");
}

TEST(NnStandardizer, RoundTripsAndLeavesConstantFeaturesUnscaled) {
  Eigen::MatrixXd d(3, 4);
  d << 1, 2, 3, 4,  //
      5, 5, 5, 5,   //
      0, 1e-20, 0, -1e-20;
  const auto s = Standardizer::Fit(d);
  EXPECT_DOUBLE_EQ(s.mean(0), 2.5);
  EXPECT_NEAR(s.scale(0), std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_EQ(s.scale(1), 1.0);
  EXPECT_EQ(s.scale(2), 1.0);
  EXPECT_EQ(s.constant, (std::vector<bool>{false, true, true}));
  const auto z = s.Apply(d);
  EXPECT_NEAR(z.row(0).mean(), 0.0, 1e-15);
  EXPECT_LT((s.Invert(z) - d).norm(), 1e-14);
}

FkDatasetOptions SolarCruiser(int samples) {
  FkDatasetOptions o;
  o.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  o.model = boom::StaticsModel::kCcsub;
  o.samples = samples;
  o.seed = 17;
  return o;
}

TEST(NnFkDataset, AllSolvesConvergeAndTheGeometryIsConsistent) {
  auto o = SolarCruiser(400);
  const auto data = GenerateFkDataset(o);
  EXPECT_EQ(data.unconverged, 0) << data.first_failure;
  ASSERT_EQ(data.inputs.cols(), 400);
  for (int i = 0; i < data.inputs.cols(); ++i) {
    const double t0 = data.inputs(0, i), t180 = data.inputs(1, i);
    EXPECT_GE(t0, 0.0);
    EXPECT_LE(t180, 85.0);
    const double x1 = data.outputs(0, i), qy = data.outputs(5, i);
    // Bending toward +x1 when the 0° tendon pulls harder, in one plane.
    if (t0 - t180 > 1.0) {
      EXPECT_GT(x1, 0.0);
      EXPECT_GT(qy, 0.0);
      EXPECT_GT(data.inputs(2, i), 0.0);  // the pulling tendon shortens
      EXPECT_LT(data.inputs(3, i), 0.0);  // the opposite one pays out
    }
    if (t180 - t0 > 1.0) {
      EXPECT_LT(x1, 0.0);
    }
    EXPECT_NEAR(data.outputs(1, i), 0.0, 1e-9);  // x2
    EXPECT_NEAR(data.outputs(4, i), 0.0, 1e-9);  // qx
    EXPECT_NEAR(data.outputs(6, i), 0.0, 1e-9);  // qz
    EXPECT_NEAR(data.outputs.col(i).segment<4>(3).norm(), 1.0, 1e-9);
  }
}

TEST(NnFkDataset, MirrorSymmetricInTheTwoTendons) {
  // Tensions (a, b) and (b, a) mirror the boom: x1 changes sign, x3 stays.
  auto o = SolarCruiser(1);
  const auto a = GenerateFkDataset(o);
  boom::StaticsLoad load;
  load.tendons = {
      {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, a.inputs(1, 0)},
      {boom::TendonRouting::kDirect, 180.0, 0.0, boom::Handedness::kRight, a.inputs(0, 0)}};
  const auto mirrored = boom::SolveStatics(o.boom, load, o.model);
  ASSERT_TRUE(mirrored.verdict.converged);
  EXPECT_NEAR(mirrored.tip.position_m.x(), -a.outputs(0, 0), 1e-8);
  EXPECT_NEAR(mirrored.tip.position_m.z(), a.outputs(2, 0), 1e-8);
  EXPECT_NEAR(mirrored.tendon_displacement_m[0], a.inputs(3, 0), 1e-10);
}

TEST(NnFkDataset, SameDataForAnyThreadingAndChebyshevClustersAtTheEnds) {
  auto o = SolarCruiser(120);
  const auto a = GenerateFkDataset(o, SequentialFor);
  const auto b = GenerateFkDataset(o, ThreadedFor);
  EXPECT_EQ(a.inputs, b.inputs);
  EXPECT_EQ(a.outputs, b.outputs);
  o.distribution = Spacing::kChebyshevRandom;
  o.samples = 2000;
  o.model = boom::StaticsModel::kCc;
  const auto c = GenerateFkDataset(o);
  int ends = 0;
  for (int i = 0; i < c.inputs.cols(); ++i) {
    if (c.inputs(0, i) < 8.5 || c.inputs(0, i) > 76.5) ++ends;
  }
  // Uniform would put 20 % in the outer tenths; the arcsine law puts 41 %.
  EXPECT_GT(ends, 0.35 * c.inputs.cols());
}

TEST(NnFkDataset, UnconvergedSolvesAreDroppedAndCounted) {
  // Beyond roughly 900 N of tension difference the Solar Cruiser boom would curl past a full
  // circle: the statics has no physical solution and says so.
  auto o = SolarCruiser(200);
  o.model = boom::StaticsModel::kCc;
  o.tension_max_n = 3000;
  const auto data = GenerateFkDataset(o);
  EXPECT_GT(data.unconverged, 0);
  EXPECT_EQ(data.inputs.cols() + data.unconverged, 200);
  EXPECT_EQ(data.outputs.cols(), data.inputs.cols());
  EXPECT_LT(data.unconverged, 200);
  EXPECT_NE(data.first_failure.find("tensions"), std::string::npos) << data.first_failure;
  EXPECT_NE(data.first_failure.find("full circle"), std::string::npos) << data.first_failure;
  EXPECT_TRUE(data.inputs.allFinite());
  EXPECT_TRUE(data.outputs.allFinite());
}

TEST(NnFkDataset, ValidationNamesTheField) {
  auto o = SolarCruiser(0);
  o.tension_max_n = -1;
  o.distribution = Spacing::kChebyshev;
  const auto e = o.Validate();
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].path, "/samples");
  EXPECT_EQ(e[1].path, "/tension_max_n");
  EXPECT_EQ(e[2].path, "/distribution");
}

TEST(NnFkDataset, ProgressCancels) {
  auto o = SolarCruiser(200);
  o.samples_per_round = 4;
  int calls = 0;
  EXPECT_THROW(GenerateFkDataset(o, SequentialFor, [&](double) { return ++calls < 2; }), Cancelled);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace cablessail::engine::nn
