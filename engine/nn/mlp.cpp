#include "engine/nn/mlp.hpp"

#include "engine/nn/infer.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cablessail::engine::nn {

void SequentialFor(int count, const std::function<void(int index)>& body) {
  for (int i = 0; i < count; ++i) body(i);
}

Random::Random(std::uint64_t seed) : engine_(seed) {}

double Random::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double Random::Normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box–Muller; 1 − u keeps the logarithm's argument in (0, 1].
  const double u1 = 1.0 - Uniform(), u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

std::uint64_t Random::Below(std::uint64_t bound) {
  // Rejection of the top partial block: exact uniformity, platform independent.
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % bound);
  std::uint64_t v;
  do {
    v = engine_();
  } while (v >= limit);
  return v % bound;
}

void Random::Shuffle(std::vector<int>& values) {
  for (std::size_t i = values.size(); i > 1; --i) {
    std::swap(values[i - 1], values[Below(i)]);
  }
}

std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

Standardizer Standardizer::Fit(const Eigen::MatrixXd& data) {
  Standardizer s;
  const Eigen::Index n = data.cols();
  s.mean = n > 0 ? Eigen::VectorXd(data.rowwise().mean()) : Eigen::VectorXd::Zero(data.rows());
  s.scale = Eigen::VectorXd::Ones(data.rows());
  s.constant.assign(data.rows(), true);
  for (Eigen::Index i = 0; i < data.rows() && n > 1; ++i) {
    const double sd = std::sqrt((data.row(i).array() - s.mean(i)).square().sum() / (n - 1));
    if (sd > kConstantFeatureStd) {
      s.scale(i) = sd;
      s.constant[i] = false;
    }
  }
  return s;
}

Eigen::MatrixXd Standardizer::Apply(const Eigen::MatrixXd& data) const {
  return (data.colwise() - mean).array().colwise() / scale.array();
}

Eigen::MatrixXd Standardizer::Invert(const Eigen::MatrixXd& scaled) const {
  return (scaled.array().colwise() * scale.array()).matrix().colwise() + mean;
}

template <typename Scalar>
Mlp<Scalar>::Mlp(std::vector<int> layer_sizes) : sizes_(std::move(layer_sizes)) {
  if (sizes_.size() < 2) throw std::invalid_argument("Mlp needs at least input and output sizes");
  Eigen::Index total = 0;
  for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
    if (sizes_[l] < 1 || sizes_[l + 1] < 1) throw std::invalid_argument("Mlp layer size < 1");
    offsets_.push_back(total);
    total += static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l] + sizes_[l + 1];
  }
  params_ = Vector::Zero(total);
}

template <typename Scalar>
void Mlp<Scalar>::Initialize(std::uint64_t seed) {
  Random rng(seed);
  params_.setZero();
  for (int l = 0; l < layers(); ++l) {
    const double fan_in = sizes_[l];
    const double sd = std::sqrt((l + 1 < layers() ? 2.0 : 1.0) / fan_in);
    const Eigen::Index count = static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l];
    for (Eigen::Index i = 0; i < count; ++i) {
      params_(Offset(l) + i) = static_cast<Scalar>(sd * rng.Normal());
    }
  }
}

template <typename Scalar>
void Mlp<Scalar>::ClearOutputRow(int row) {
  const int l = layers() - 1;
  MatrixMap(params_.data() + Offset(l), sizes_[l + 1], sizes_[l]).row(row).setZero();
  params_(Offset(l) + static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l] + row) = Scalar(0);
}

template <typename Scalar>
typename Mlp<Scalar>::ConstMatrixMap Mlp<Scalar>::Weight(int layer) const {
  return ConstMatrixMap(params_.data() + Offset(layer), sizes_[layer + 1], sizes_[layer]);
}

template <typename Scalar>
typename Mlp<Scalar>::ConstVectorMap Mlp<Scalar>::Bias(int layer) const {
  return ConstVectorMap(
      params_.data() + Offset(layer) + static_cast<Eigen::Index>(sizes_[layer + 1]) * sizes_[layer],
      sizes_[layer + 1]);
}

template <typename Scalar>
typename Mlp<Scalar>::MatrixMap Mlp<Scalar>::WeightGrad(Vector& grad, int layer) const {
  return MatrixMap(grad.data() + Offset(layer), sizes_[layer + 1], sizes_[layer]);
}

template <typename Scalar>
void Mlp<Scalar>::Forward(const Eigen::Ref<const Matrix>& x, Matrix& y, Workspace& ws) const {
  const int L = layers();
  ws.activations.resize(L);
  for (int l = 0; l < L; ++l) {
    Matrix& a = (l + 1 < L) ? ws.activations[l] : y;
    a.resize(sizes_[l + 1], x.cols());
    if (l == 0) {
      a.noalias() = Weight(l) * x;
    } else {
      a.noalias() = Weight(l) * ws.activations[l - 1];
    }
    a.colwise() += Bias(l);
    if (l + 1 < L) a = a.cwiseMax(Scalar(0));  // ReLU, Eq 3.18
  }
}

template <typename Scalar>
double Mlp<Scalar>::LossAndGradient(const Eigen::Ref<const Matrix>& x,
                                    const Eigen::Ref<const Matrix>& r, Vector& grad_sum,
                                    Workspace& ws) const {
  const int L = layers();
  Forward(x, ws.delta, ws);
  // δ_out = y − r (Eq 3.19 with the sign of the descent direction folded in).
  ws.delta -= r;
  double loss = 0.0;
  for (Eigen::Index i = 0; i < ws.delta.size(); ++i) {
    const double d = ws.delta.data()[i];
    loss += d * d;
  }
  for (int l = L - 1; l >= 0; --l) {
    Eigen::Map<Vector> db(
        grad_sum.data() + Offset(l) + static_cast<Eigen::Index>(sizes_[l + 1]) * sizes_[l],
        sizes_[l + 1]);
    db.noalias() += ws.delta.rowwise().sum();
    if (l == 0) {
      WeightGrad(grad_sum, l).noalias() += ws.delta * x.transpose();  // Eq 3.20
    } else {
      const Matrix& a_prev = ws.activations[l - 1];
      WeightGrad(grad_sum, l).noalias() += ws.delta * a_prev.transpose();  // Eq 3.20, 3.22
      ws.delta_next.noalias() = Weight(l).transpose() * ws.delta;          // Eq 3.21
      ws.delta_next = (a_prev.array() > Scalar(0)).select(ws.delta_next, Scalar(0));  // Eq 3.23
      ws.delta.swap(ws.delta_next);
    }
  }
  return 0.5 * loss;
}

FieldErrors TrainOptions::Validate() const {
  FieldErrors errors;
  if (epochs < 1) errors.push_back({"/epochs", "must be >= 1"});
  if (batch_size < 1) errors.push_back({"/batch_size", "must be >= 1"});
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate))
    errors.push_back({"/learning_rate", "must be a finite number > 0"});
  if (!(adam_beta1 >= 0.0 && adam_beta1 < 1.0))
    errors.push_back({"/adam_beta1", "must be in [0, 1)"});
  if (!(adam_beta2 >= 0.0 && adam_beta2 < 1.0))
    errors.push_back({"/adam_beta2", "must be in [0, 1)"});
  if (!(adam_epsilon > 0.0)) errors.push_back({"/adam_epsilon", "must be > 0"});
  if (shards < 1) errors.push_back({"/shards", "must be >= 1"});
  if (batches_per_progress < 1) errors.push_back({"/batches_per_progress", "must be >= 1"});
  return errors;
}

// One optimiser step of the parameters `w` from the mini-batch's mean gradient: SGD (Eq 3.24),
// or Adam with bias correction (Kingma & Ba 2015; `step` counts its steps, m and v its moments).
template <typename Scalar, typename Vector>
void OptimizerStep(Vector& w, const Vector& grad, const TrainOptions& options, Vector& adam_m,
                   Vector& adam_v, long& step) {
  if (options.optimizer == Optimizer::kSgd) {
    w -= Scalar(options.learning_rate) * grad;  // Eq 3.24
  } else {
    ++step;
    const Scalar b1 = Scalar(options.adam_beta1), b2 = Scalar(options.adam_beta2);
    adam_m = b1 * adam_m + (Scalar(1) - b1) * grad;
    adam_v = b2 * adam_v + (Scalar(1) - b2) * grad.cwiseProduct(grad);
    const double c1 = 1.0 - std::pow(options.adam_beta1, static_cast<double>(step));
    const double c2 = 1.0 - std::pow(options.adam_beta2, static_cast<double>(step));
    const Scalar lr = Scalar(options.learning_rate / c1);
    const Scalar inv_c2 = Scalar(1.0 / c2);
    const Scalar eps = Scalar(options.adam_epsilon);
    w.array() -= lr * adam_m.array() / ((adam_v.array() * inv_c2).sqrt() + eps);
  }
}

template <typename Scalar>
TrainReport Train(Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x_train,
                  const typename Mlp<Scalar>::Matrix& r_train,
                  const typename Mlp<Scalar>::Matrix* x_validation,
                  const typename Mlp<Scalar>::Matrix* r_validation, const TrainOptions& options,
                  const ParallelFor& parallel_for, const ProgressCallback& progress,
                  const EpochCallback& on_epoch) {
  using Matrix = typename Mlp<Scalar>::Matrix;
  using Vector = typename Mlp<Scalar>::Vector;
  const auto option_errors = options.Validate();
  if (!option_errors.empty()) {
    throw std::invalid_argument("TrainOptions" + option_errors[0].path + " " +
                                option_errors[0].message);
  }
  const int n = static_cast<int>(x_train.cols());
  const int in = net.layer_sizes().front(), out = net.layer_sizes().back();
  if (x_train.rows() != in || r_train.rows() != out || r_train.cols() != n || n < 1) {
    throw std::invalid_argument("Train: data shape does not match the network");
  }
  const bool validate = x_validation && r_validation && x_validation->cols() > 0;
  const int batch = std::min(options.batch_size, n);
  const int batches = (n + batch - 1) / batch;
  const int shards = options.shards;
  const Eigen::Index P = net.parameters().size();

  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  Random shuffler(DeriveSeed(options.seed, 1));

  std::vector<Vector> shard_grad(shards, Vector::Zero(P));
  std::vector<typename Mlp<Scalar>::Workspace> workspaces(shards);
  std::vector<Matrix> shard_x(shards), shard_r(shards);
  std::vector<double> shard_loss(shards, 0.0);
  Vector grad(P), adam_m = Vector::Zero(P), adam_v = Vector::Zero(P);
  long step = 0;

  TrainReport report;
  const double total_batches = static_cast<double>(options.epochs) * batches;
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    shuffler.Shuffle(order);
    double epoch_loss = 0.0;
    for (int b = 0; b < batches; ++b) {
      const int begin = b * batch, size = std::min(batch, n - begin);
      // Shard s takes columns [s·size/shards, (s+1)·size/shards) of the mini-batch.
      parallel_for(shards, [&](int s) {
        const int c0 = static_cast<int>(static_cast<long>(s) * size / shards);
        const int c1 = static_cast<int>(static_cast<long>(s + 1) * size / shards);
        shard_grad[s].setZero();
        shard_loss[s] = 0.0;
        if (c1 <= c0) return;
        Matrix& xs = shard_x[s];
        Matrix& rs = shard_r[s];
        xs.resize(in, c1 - c0);
        rs.resize(out, c1 - c0);
        for (int c = c0; c < c1; ++c) {
          const int k = order[begin + c];
          xs.col(c - c0) = x_train.col(k);
          rs.col(c - c0) = r_train.col(k);
        }
        shard_loss[s] = net.LossAndGradient(xs, rs, shard_grad[s], workspaces[s]);
      });
      // Fixed summation order: shard 0, 1, ..., so a seed reproduces the run.
      grad = shard_grad[0];
      double loss = shard_loss[0];
      for (int s = 1; s < shards; ++s) {
        grad += shard_grad[s];
        loss += shard_loss[s];
      }
      grad *= Scalar(1.0 / size);
      loss /= size;
      if (!std::isfinite(loss) || !grad.allFinite()) {
        report.finite = false;
        report.message = "loss became non-finite at epoch " + std::to_string(epoch + 1) +
                         ", mini-batch " + std::to_string(b + 1) + " (learning rate too large?)";
        return report;
      }
      epoch_loss += loss * size;
      OptimizerStep<Scalar>(net.parameters(), grad, options, adam_m, adam_v, step);
      if (progress && ((b + 1) % options.batches_per_progress == 0 || b + 1 == batches)) {
        if (!progress((static_cast<double>(epoch) * batches + b + 1) / total_batches)) {
          throw Cancelled{};
        }
      }
    }
    report.training_loss.push_back(epoch_loss / n);
    if (validate) {
      const double v = MeanLoss(net, *x_validation, *r_validation, parallel_for);
      report.validation_loss.push_back(v);
      if (!std::isfinite(v)) {
        report.finite = false;
        report.message = "validation loss became non-finite at epoch " + std::to_string(epoch + 1);
        return report;
      }
    }
    if (on_epoch) on_epoch(report);
  }
  report.message = "trained " + std::to_string(options.epochs) + " epochs";
  return report;
}

template <typename Scalar>
double MeanLoss(const Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x,
                const typename Mlp<Scalar>::Matrix& r, const ParallelFor& parallel_for) {
  using Matrix = typename Mlp<Scalar>::Matrix;
  const Eigen::Index n = x.cols();
  if (n == 0) return 0.0;
  const int blocks = static_cast<int>((n + kEvalBlock - 1) / kEvalBlock);
  std::vector<double> sums(blocks, 0.0);
  parallel_for(blocks, [&](int k) {
    const Eigen::Index c0 = static_cast<Eigen::Index>(k) * kEvalBlock;
    const Eigen::Index cols = std::min<Eigen::Index>(kEvalBlock, n - c0);
    Matrix y;
    Evaluate(net, x.middleCols(c0, cols), y);
    y -= r.middleCols(c0, cols);
    double s = 0.0;
    for (Eigen::Index i = 0; i < y.size(); ++i) {
      const double d = y.data()[i];
      s += d * d;
    }
    sums[k] = s;
  });
  double total = 0.0;
  for (double s : sums) total += s;
  return 0.5 * total / static_cast<double>(n);
}

template <typename Scalar>
typename Mlp<Scalar>::Matrix Predict(const Mlp<Scalar>& net, const typename Mlp<Scalar>::Matrix& x,
                                     const ParallelFor& parallel_for) {
  using Matrix = typename Mlp<Scalar>::Matrix;
  const Eigen::Index n = x.cols();
  Matrix out(net.layer_sizes().back(), n);
  const int blocks = static_cast<int>((n + kEvalBlock - 1) / kEvalBlock);
  parallel_for(blocks, [&](int k) {
    const Eigen::Index c0 = static_cast<Eigen::Index>(k) * kEvalBlock;
    const Eigen::Index cols = std::min<Eigen::Index>(kEvalBlock, n - c0);
    Matrix y;
    Evaluate(net, x.middleCols(c0, cols), y);
    out.middleCols(c0, cols) = y;
  });
  return out;
}

template class Mlp<float>;
template class Mlp<double>;

#define CABLESSAIL_NN_INSTANTIATE(S)                                                               \
  template TrainReport Train<S>(Mlp<S>&, const Mlp<S>::Matrix&, const Mlp<S>::Matrix&,             \
                                const Mlp<S>::Matrix*, const Mlp<S>::Matrix*, const TrainOptions&, \
                                const ParallelFor&, const ProgressCallback&,                       \
                                const EpochCallback&);                                             \
  template double MeanLoss<S>(const Mlp<S>&, const Mlp<S>::Matrix&, const Mlp<S>::Matrix&,         \
                              const ParallelFor&);                                                 \
  template Mlp<S>::Matrix Predict<S>(const Mlp<S>&, const Mlp<S>::Matrix&, const ParallelFor&);
CABLESSAIL_NN_INSTANTIATE(float)
CABLESSAIL_NN_INSTANTIATE(double)
#undef CABLESSAIL_NN_INSTANTIATE

}  // namespace cablessail::engine::nn
