// Fully connected regression network (thesis §3.4): hidden layers with ReLU, f(z) = max(0, z)
// (Eq 3.18), a linear output layer, and the half-mean-squared-error loss of Eq 3.17 averaged over
// a mini-batch,
//     J = 1/(2B) · Σ_t ‖r_t − y_t‖²,
// with the gradients of Eqs 3.19–3.23 (back-propagation, written here in matrix form:
// δ_out = y − r; dW_l = δ_l · a_{l−1}ᵀ; db_l = Σ_t δ_l; δ_{l−1} = (W_lᵀ δ_l) ⊙ [a_{l−1} > 0]).
// Updates: gradient descent w ← w − η ∂J/∂w (Eq 3.24; the thesis uses η = 1e-4) or Adam
// (Kingma & Ba 2015).
//
// Layout: one flat parameter vector; layer l holds W_l (out × in, column-major) then b_l (out).
// Data are column-major matrices of features × samples, so a mini-batch or a shard of it is a
// contiguous block of columns and every layer is one matrix-matrix product.
//
// Threads: the engine has none. LossAndGradient() works on any block of columns and returns SUMS
// (not means), so a caller may split a mini-batch into shards, compute them in parallel and add
// the shard gradients in shard order (fixed order → reproducible on one machine). Train() does
// exactly that through an injected ParallelFor.
//
// Scalar: float for training speed (SSE2 packs 4 floats), double for checks. Inputs and outputs
// are standardised with Standardizer (stored with the weights); the loss is in standardised
// output units.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/common/status.hpp"

namespace cablessail::engine::nn {

// Runs body(0) ... body(count − 1), possibly concurrently; returns when all are done. Bodies write
// only to their own slot. The engine's default is SequentialFor.
using ParallelFor = std::function<void(int count, const std::function<void(int index)>& body)>;
void SequentialFor(int count, const std::function<void(int index)>& body);

// Seeded random numbers with our own mapping from bits (std distributions are
// implementation-defined): 64-bit Mersenne Twister, 53 bits → [0, 1), Box–Muller normals.
class Random {
 public:
  explicit Random(std::uint64_t seed);
  double Uniform();                          // [0, 1)
  double Normal();                           // N(0, 1)
  std::uint64_t Below(std::uint64_t bound);  // uniform integer in [0, bound), bound > 0
  void Shuffle(std::vector<int>& values);    // Fisher–Yates with Below()

 private:
  std::mt19937_64 engine_;  // the engine is fully specified by the standard
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// Independent sub-seed number `stream` of `seed` (SplitMix64 of both).
std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream);

// x_scaled = (x − mean) / scale per feature. A feature whose standard deviation is below 1e-9
// (in its SI unit; e.g. an out-of-plane pose component that is zero up to rounding) keeps scale 1,
// so rounding noise is not blown up.
inline constexpr double kConstantFeatureStd = 1e-9;
struct Standardizer {
  Eigen::VectorXd mean, scale;
  std::vector<bool> constant;  // per feature: standard deviation below kConstantFeatureStd
  static Standardizer Fit(const Eigen::MatrixXd& data);  // features × samples
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& data) const;
  Eigen::MatrixXd Invert(const Eigen::MatrixXd& scaled) const;
};

enum class Optimizer { kSgd, kAdam };

template <typename Scalar>
class Mlp {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using MatrixMap = Eigen::Map<Matrix>;
  using ConstMatrixMap = Eigen::Map<const Matrix>;
  using ConstVectorMap = Eigen::Map<const Vector>;

  // Scratch space of one forward/backward pass; one per shard (never shared between threads).
  struct Workspace {
    std::vector<Matrix> activations;  // per layer output (a_1 .. a_L)
    Matrix delta, delta_next;
  };

  // layer_sizes = [inputs, hidden..., outputs]; at least 2 entries, all >= 1.
  explicit Mlp(std::vector<int> layer_sizes);

  // He initialisation: hidden-layer weights ~ N(0, 2 / fan_in) (ReLU follows), output-layer
  // weights ~ N(0, 1 / fan_in) (linear), biases 0; drawn in parameter order from Random(seed).
  void Initialize(std::uint64_t seed);

  // Zeroes output `row` of the last layer (its weights and bias). For an output that is constant
  // in the training data (standardised targets zero up to rounding) the row then stays zero under
  // training (its gradient is the residual, ~0), so it predicts the mean exactly and sends no
  // gradient into the hidden layers.
  void ClearOutputRow(int row);

  const std::vector<int>& layer_sizes() const { return sizes_; }
  int layers() const { return static_cast<int>(sizes_.size()) - 1; }  // weight layers
  Vector& parameters() { return params_; }
  const Vector& parameters() const { return params_; }
  ConstMatrixMap Weight(int layer) const;
  ConstVectorMap Bias(int layer) const;

  // y = network(x) for the columns of x (standardised units), as the training pass computes it
  // (Eigen matrix products; a column's last bits may depend on the batch). Evaluation and
  // prediction use Evaluate() (engine/nn/infer.hpp).
  void Forward(const Eigen::Ref<const Matrix>& x, Matrix& y, Workspace& ws) const;

  // Over the columns of x and targets r: returns Σ_t ½‖y_t − r_t‖² and ADDS Σ_t ∂(½‖y_t − r_t‖²)/∂w
  // to grad_sum (sized parameters().size()). Divide by the batch size for the mean loss of Eq 3.17.
  double LossAndGradient(const Eigen::Ref<const Matrix>& x, const Eigen::Ref<const Matrix>& r,
                         Vector& grad_sum, Workspace& ws) const;

 private:
  Eigen::Index Offset(int layer) const { return offsets_[layer]; }
  MatrixMap WeightGrad(Vector& grad, int layer) const;

  std::vector<int> sizes_;
  std::vector<Eigen::Index> offsets_;  // start of W_l in params_; b_l follows W_l
  Vector params_;
};

struct TrainOptions {
  int epochs = 1;
  int batch_size = 128;
  double learning_rate = 1e-4;
  Optimizer optimizer = Optimizer::kSgd;
  double adam_beta1 = 0.9, adam_beta2 = 0.999, adam_epsilon = 1e-8;
  std::uint64_t seed = 0;  // mini-batch order (the initialisation is the caller's)
  int shards = 1;          // each mini-batch is split into this many column blocks
  // Progress is reported (and cancellation checked) every this many mini-batches and per epoch.
  int batches_per_progress = 8;

  FieldErrors Validate() const;
};

struct TrainReport {
  std::vector<double> training_loss;    // per epoch: mean of the mini-batch losses (Eq 3.17)
  std::vector<double> validation_loss;  // per epoch, after the epoch's updates; empty if none
  bool finite = true;                   // false: a loss became NaN/inf, training stopped
  std::string message;
};

// Called after every epoch with the report so far (epochs done = training_loss.size()).
using EpochCallback = std::function<void(const TrainReport&)>;

// Mini-batch training on standardised data (features × samples). Each epoch reshuffles the
// training columns with Random(DeriveSeed(seed, epoch)); the last mini-batch may be smaller.
// progress(fraction) returning false throws Cancelled.
template <typename Scalar>
TrainReport Train(Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x_train,
                  const typename Mlp<Scalar>::Matrix& r_train,
                  const typename Mlp<Scalar>::Matrix* x_validation,
                  const typename Mlp<Scalar>::Matrix* r_validation, const TrainOptions& options,
                  const ParallelFor& parallel_for = SequentialFor,
                  const ProgressCallback& progress = nullptr,
                  const EpochCallback& on_epoch = nullptr);

// Mean half-MSE (Eq 3.17) of the network on (x, r). Evaluated in fixed blocks of kEvalBlock
// columns (independent of the thread count) through parallel_for, summed in block order. MeanLoss
// and Predict run the evaluation forward pass (engine/nn/infer.hpp), whose bits do not depend on
// the batch; Forward (the training pass, inside LossAndGradient) is Eigen's matrix products.
constexpr int kEvalBlock = 1024;
template <typename Scalar>
double MeanLoss(const Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x,
                const typename Mlp<Scalar>::Matrix& r,
                const ParallelFor& parallel_for = SequentialFor);

// Network outputs for the columns of x, in blocks as MeanLoss.
template <typename Scalar>
typename Mlp<Scalar>::Matrix Predict(const Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x,
                                     const ParallelFor& parallel_for = SequentialFor);

extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace cablessail::engine::nn
