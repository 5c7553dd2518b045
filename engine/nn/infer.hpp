// The evaluation forward pass of a trained Mlp (engine/nn/mlp.hpp): the one function that turns
// inputs into outputs wherever a network is evaluated rather than trained — the validation loss
// and RMSE a training run reports (MeanLoss, Predict, RegressionNetwork::Predict) and the predict
// endpoint that answers with a stored model. So a stored model re-predicting its validation data
// gives the reported numbers to the last bit.
//
// Each output element is computed by one fixed formula, independent of the batch it is in:
//     a_i = b_i;  a_i = a_i + W_ik · x_k  for k = 0, 1, ..., K − 1 (a product, then a sum);
//     hidden layers: a_i = max(a_i, 0) (ReLU, Eq 3.18)
// in the network's scalar, with the source compiled without floating-point contraction
// (-ffp-contract=off; no fused multiply-add) and without reassociation. The batch is cut into
// chunks of kInferLanes samples (the last one padded with zeros) that every layer processes as
// vectors across the samples (16 bytes with SSE2, which every x86-64 has, or 32 with AVX2 where
// the processor has it, chosen at run time; neither uses FMA), a few output nodes at a time held
// in registers; every sample goes through the same operations in its lane, so a pose predicted
// alone, in a batch, in any position of one, or on either vector width gives the same bits.
//
// Threads: none (callers split a batch into column blocks, as MeanLoss and Predict do).
#pragma once

#include <Eigen/Core>

#include "engine/nn/mlp.hpp"

namespace cablessail::engine::nn {

inline constexpr int kInferLanes = 8;  // samples per chunk

// Which vector width runs: the widest the processor has (kAuto), or one of them (for tests that
// compare the two; kWide falls back to kNarrow on a processor without AVX2).
enum class InferPath { kAuto, kNarrow /* 16-byte vectors, SSE2 */, kWide /* 32-byte, AVX2 */ };
// True when kWide really runs the AVX2 code here.
bool WideInferenceAvailable();

// y = network(x) for the columns of x (features × samples, standardised units); y is resized to
// outputs × samples.
template <typename Scalar>
void Evaluate(const Mlp<Scalar>& net, const Eigen::Ref<const typename Mlp<Scalar>::Matrix>& x,
              typename Mlp<Scalar>::Matrix& y, InferPath path = InferPath::kAuto);

}  // namespace cablessail::engine::nn
