// The network's evaluation forward pass (engine/nn/infer.hpp): one formula per output element,
// so a pose's outputs have the same bits alone, in any batch, at any position, on either vector
// width; the formula itself against a scalar reference; the training pass (Eigen products) to
// float rounding; and a trained nn_fk model's reported validation numbers re-predicted exactly.
#include <gtest/gtest.h>

#include <cstring>
#include <numeric>

#include "engine/boom/boom.hpp"
#include "engine/nn/fk_training.hpp"
#include "engine/nn/infer.hpp"
#include "engine/nn/mlp.hpp"

namespace cablessail::engine::nn {
namespace {

using MatF = Mlp<float>::Matrix;

MatF RandomInputs(int rows, int cols, std::uint64_t seed) {
  Random rng(seed);
  MatF m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = static_cast<float>(4.0 * rng.Uniform() - 2.0);
  return m;
}

Mlp<float> Net(std::vector<int> sizes, std::uint64_t seed) {
  Mlp<float> net(std::move(sizes));
  net.Initialize(seed);
  // non-zero biases, so the bias term is exercised too
  Random rng(seed + 1);
  for (int l = 0; l < net.layers(); ++l) {
    const Eigen::Index start = net.Bias(l).data() - net.parameters().data();
    for (Eigen::Index i = 0; i < net.Bias(l).size(); ++i)
      net.parameters()(start + i) = static_cast<float>(0.2 * rng.Normal());
  }
  return net;
}

bool SameBits(const MatF& a, const MatF& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

// The documented formula, one element at a time in plain scalar code.
MatF Reference(const Mlp<float>& net, const MatF& x) {
  MatF a = x;
  for (int l = 0; l < net.layers(); ++l) {
    const auto w = net.Weight(l);
    const auto b = net.Bias(l);
    MatF next(w.rows(), a.cols());
    for (Eigen::Index t = 0; t < a.cols(); ++t) {
      for (Eigen::Index i = 0; i < w.rows(); ++i) {
        float acc = b(i);
        for (Eigen::Index k = 0; k < w.cols(); ++k) {
          const float product = w(i, k) * a(k, t);
          acc = acc + product;
        }
        next(i, t) = (l + 1 < net.layers() && !(acc > 0.0f)) ? 0.0f : acc;
      }
    }
    a = next;
  }
  return a;
}

TEST(NnInfer, APoseHasTheSameBitsAloneInAnyBatchAndAtAnyPosition) {
  const auto net = Net({4, 100, 100, 100, 7}, 5);  // the thesis' 3×100 network
  const MatF x = RandomInputs(4, 203, 9);          // not a multiple of the chunk width
  MatF all;
  Evaluate(net, x, all);
  ASSERT_EQ(all.rows(), 7);
  ASSERT_EQ(all.cols(), 203);
  for (int t = 0; t < 203; t += 7) {
    MatF one;
    Evaluate(net, x.col(t), one);
    EXPECT_TRUE(SameBits(one, all.col(t))) << "pose " << t;
  }
  // every offset and length of a sub-batch, and the batch reversed
  for (int start : {0, 1, 3, 8, 13}) {
    for (int length : {1, 2, 7, 9, 17, 64}) {
      MatF part;
      Evaluate(net, x.middleCols(start, length), part);
      EXPECT_TRUE(SameBits(part, all.middleCols(start, length))) << start << "+" << length;
    }
  }
  MatF reversed_x = x.rowwise().reverse(), reversed;
  Evaluate(net, reversed_x, reversed);
  EXPECT_TRUE(SameBits(MatF(reversed.rowwise().reverse()), all));
  // Predict (blocks of kEvalBlock, threads) is the same pass
  EXPECT_TRUE(SameBits(Predict(net, x), all));
}

TEST(NnInfer, BothVectorWidthsGiveTheSameBitsAndTheReferenceFormula) {
  for (const auto& sizes : std::vector<std::vector<int>>{
           {4, 100, 100, 100, 7}, {4, 16, 16, 7}, {3, 1, 2}, {5, 13, 11, 1}}) {
    const auto net = Net(sizes, 11);
    const MatF x = RandomInputs(sizes.front(), 37, 12);
    MatF narrow, wide;
    Evaluate(net, x, narrow, InferPath::kNarrow);
    Evaluate(net, x, wide, InferPath::kWide);
    EXPECT_TRUE(SameBits(narrow, wide)) << "layers " << sizes.size();
    EXPECT_TRUE(SameBits(narrow, Reference(net, x))) << "layers " << sizes.size();
  }
  if (!WideInferenceAvailable()) GTEST_SKIP() << "no AVX2 here: only the 16-byte path ran";
}

TEST(NnInfer, AgreesWithTheTrainingPassToFloatRounding) {
  const auto net = Net({4, 100, 100, 100, 7}, 21);
  const MatF x = RandomInputs(4, 300, 22);
  MatF eval, train;
  Mlp<float>::Workspace ws;
  Evaluate(net, x, eval);
  net.Forward(x, train, ws);
  const float scale = train.cwiseAbs().maxCoeff();
  EXPECT_LE((eval - train).cwiseAbs().maxCoeff(), 1e-5f * scale);
}

TEST(NnInfer, EmptyBatchAndShapeErrors) {
  const auto net = Net({4, 8, 7}, 1);
  MatF y;
  Evaluate(net, MatF(4, 0), y);
  EXPECT_EQ(y.cols(), 0);
  EXPECT_THROW(Evaluate(net, MatF(3, 2), y), std::invalid_argument);
}

// A small nn_fk training run: its reported validation RMSEs and validation loss are what the
// stored model predicts for the same validation inputs, to the last bit.
TEST(NnInfer, ReportedValidationNumbersAreReproducedExactly) {
  FkTrainingSpec spec;
  spec.dataset.boom = boom::FindBoomPreset("solar_cruiser")->spec;
  spec.dataset.model = boom::StaticsModel::kCc;
  spec.dataset.samples = 300;
  spec.validation_samples = 37;
  spec.layers = 2;
  spec.nodes = 12;
  spec.training.epochs = 5;
  spec.training.batch_size = 32;
  spec.training.learning_rate = 1e-3;
  spec.training.optimizer = Optimizer::kAdam;
  spec.seed = 7;
  const auto r = TrainFkNetwork(spec, SequentialFor, nullptr);
  ASSERT_TRUE(r.verdict.converged) << r.verdict.message;
  const Eigen::MatrixXd x_same = r.data.inputs.rightCols(r.validation);
  const auto same = PoseRmse(r.model.Predict(x_same), r.data.outputs.rightCols(r.validation));
  const auto other = PoseRmse(r.model.Predict(r.other_data.inputs), r.other_data.outputs);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(same.per_output[i], r.rmse_same.per_output[i]) << i;
    EXPECT_EQ(other.per_output[i], r.rmse_other.per_output[i]) << i;
  }
  // one pose at a time gives the same outputs as the whole set
  const Eigen::MatrixXd whole = r.model.Predict(x_same);
  for (int t = 0; t < r.validation; ++t) {
    const Eigen::MatrixXd one = r.model.Predict(x_same.col(t));
    for (int i = 0; i < 7; ++i) EXPECT_EQ(one(i, 0), whole(i, t)) << t << "," << i;
  }
  // the training range is the training part's
  EXPECT_EQ(r.model.input_min, r.data.inputs.leftCols(r.training).rowwise().minCoeff());
  EXPECT_EQ(r.model.input_max, r.data.inputs.leftCols(r.training).rowwise().maxCoeff());
}

}  // namespace
}  // namespace cablessail::engine::nn
