// The evaluation forward pass (engine/nn/infer.hpp). Compiled with -ffp-contract=off
// (CMakeLists.txt): a product and a sum stay two roundings whatever the instruction set.
#include "engine/nn/infer.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

namespace cablessail::engine::nn {
namespace {

// A chunk's activations: node k's kInferLanes samples at [k · kInferLanes, (k + 1) · kInferLanes),
// processed as vectors of `Bytes` bytes (GCC/Clang vector extensions: lane-by-lane products and
// sums), P of them per node.
template <typename Scalar, int Bytes>
struct Lanes {
  typedef Scalar Vec __attribute__((vector_size(Bytes), may_alias));
  // the lanes of a comparison: all ones where true
  using Int = std::conditional_t<sizeof(Scalar) == 4, std::int32_t, std::int64_t>;
  typedef Int Mask __attribute__((vector_size(Bytes)));
  static constexpr int kPerVec = Bytes / static_cast<int>(sizeof(Scalar));
  static constexpr int P = kInferLanes / kPerVec;
  static_assert(P >= 1 && P * kPerVec == kInferLanes);
};

// One layer's weights in the order the register blocks read them: for each block of R output
// nodes (the last block the remainder), for each input k, W(i0 .. i0 + R − 1, k).
template <typename Scalar>
struct PackedLayer {
  const Scalar* weights = nullptr;  // into the storage Pack() fills
  const Scalar* bias = nullptr;
  int inputs = 0, outputs = 0;
  bool relu = false;
};

template <typename Scalar>
std::vector<PackedLayer<Scalar>> Pack(const Mlp<Scalar>& net, int rows,
                                      std::vector<Scalar>& storage) {
  std::vector<PackedLayer<Scalar>> layers(net.layers());
  storage.clear();
  storage.reserve(net.parameters().size());
  std::vector<size_t> starts;
  for (int l = 0; l < net.layers(); ++l) {
    auto& p = layers[l];
    const auto w = net.Weight(l);
    p.inputs = static_cast<int>(w.cols());
    p.outputs = static_cast<int>(w.rows());
    p.bias = net.Bias(l).data();
    p.relu = l + 1 < net.layers();
    starts.push_back(storage.size());
    for (int i0 = 0; i0 < p.outputs; i0 += rows) {
      const int r_end = std::min(p.outputs, i0 + rows);
      for (int k = 0; k < p.inputs; ++k) {
        for (int i = i0; i < r_end; ++i) storage.push_back(w(i, k));
      }
    }
  }
  for (int l = 0; l < net.layers(); ++l) layers[l].weights = storage.data() + starts[l];
  return layers;
}

// The kernel below is inlined into each instruction-set entry point (Run*), so it is compiled
// once per instruction set; it touches raw pointers only.
#define CABLESSAIL_INLINE inline __attribute__((always_inline))

// Output nodes [i0, i0 + R) of one layer for one chunk; w points at the block's packed weights.
template <typename Scalar, int Bytes, int R>
CABLESSAIL_INLINE void RowBlock(const PackedLayer<Scalar>& layer, const Scalar* w, int i0,
                                const Scalar* in, Scalar* out) {
  using L = Lanes<Scalar, Bytes>;
  using Vec = typename L::Vec;
  constexpr int P = L::P;
  Vec acc[R][P];
  for (int r = 0; r < R; ++r) {
    Vec b = {};
    for (int c = 0; c < L::kPerVec; ++c) b[c] = layer.bias[i0 + r];
    for (int p = 0; p < P; ++p) acc[r][p] = b;
  }
  for (int k = 0; k < layer.inputs; ++k) {
    const Vec* x = reinterpret_cast<const Vec*>(in + static_cast<long>(k) * kInferLanes);
    const Scalar* wk = w + static_cast<long>(k) * R;
    for (int r = 0; r < R; ++r) {
      const Scalar weight = wk[r];
      for (int p = 0; p < P; ++p) acc[r][p] = acc[r][p] + weight * x[p];
    }
  }
  for (int r = 0; r < R; ++r) {
    if (layer.relu) {  // max(a, 0): the lanes where a > 0 kept, the others +0
      const Vec zero = {};
      for (int p = 0; p < P; ++p) {
        const typename L::Mask positive = acc[r][p] > zero;
        acc[r][p] = reinterpret_cast<Vec>(reinterpret_cast<typename L::Mask>(acc[r][p]) & positive);
      }
    }
    Vec* o = reinterpret_cast<Vec*>(out + static_cast<long>(i0 + r) * kInferLanes);
    for (int p = 0; p < P; ++p) o[p] = acc[r][p];
  }
}

// The last `rows` (<= R) nodes of a layer as one block of that many.
template <typename Scalar, int Bytes, int R>
CABLESSAIL_INLINE void RemainderRows(int rows, const PackedLayer<Scalar>& layer, const Scalar* w,
                                     int i0, const Scalar* in, Scalar* out) {
  if constexpr (R > 0) {
    if (rows == R) return RowBlock<Scalar, Bytes, R>(layer, w, i0, in, out);
    RemainderRows<Scalar, Bytes, R - 1>(rows, layer, w, i0, in, out);
  }
}

// One layer for one chunk, `Rows` nodes per register block.
template <typename Scalar, int Bytes, int Rows>
CABLESSAIL_INLINE void Layer(const PackedLayer<Scalar>& layer, const Scalar* in, Scalar* out) {
  const Scalar* w = layer.weights;
  int i0 = 0;
  for (; i0 + Rows <= layer.outputs; i0 += Rows) {
    RowBlock<Scalar, Bytes, Rows>(layer, w, i0, in, out);
    w += static_cast<long>(Rows) * layer.inputs;
  }
  RemainderRows<Scalar, Bytes, Rows - 1>(layer.outputs - i0, layer, w, i0, in, out);
}

// What one call evaluates: x (inputs × n, column stride x_stride) into y (outputs × n, dense),
// through `count` packed layers, with two scratch buffers of width × kInferLanes aligned scalars.
template <typename Scalar>
struct Batch {
  const PackedLayer<Scalar>* layers;
  int count, inputs, outputs;
  const Scalar* x;
  long x_stride, n;
  Scalar* y;
  Scalar *a, *b;
};

// Every column of the batch, a chunk of kInferLanes at a time (the last padded with zeros).
template <typename Scalar, int Bytes, int Rows>
CABLESSAIL_INLINE void Chunks(const Batch<Scalar>& batch) {
  for (long t0 = 0; t0 < batch.n; t0 += kInferLanes) {
    Scalar *a = batch.a, *b = batch.b;
    const int cols = static_cast<int>(std::min<long>(kInferLanes, batch.n - t0));
    for (int k = 0; k < batch.inputs; ++k) {
      for (int c = 0; c < kInferLanes; ++c)
        a[k * kInferLanes + c] = c < cols ? batch.x[k + (t0 + c) * batch.x_stride] : Scalar(0);
    }
    for (int l = 0; l < batch.count; ++l) {
      Layer<Scalar, Bytes, Rows>(batch.layers[l], a, b);
      Scalar* t = a;
      a = b;
      b = t;
    }
    for (int c = 0; c < cols; ++c) {
      for (int i = 0; i < batch.outputs; ++i)
        batch.y[i + (t0 + c) * batch.outputs] = a[i * kInferLanes + c];
    }
  }
}

// The entry points: 16-byte vectors (SSE2, every x86-64) and, where the processor has them,
// 32-byte ones (AVX2, chosen at run time; no FMA: the products and sums round as in SSE2, so
// both give the same bits). Register blocks: 3 nodes × 4 vectors, or 6 nodes × 2 vectors.
constexpr int kRows16 = 3, kRows32 = 6;
template <typename Scalar>
void Run16(const Batch<Scalar>& batch) {
  Chunks<Scalar, 16, kRows16>(batch);
}
#if defined(__x86_64__) && !defined(__AVX2__)
#define CABLESSAIL_INFER_AVX2 1
template <typename Scalar>
__attribute__((target("avx2"))) void Run32(const Batch<Scalar>& batch) {
  Chunks<Scalar, 32, kRows32>(batch);
}
#endif

}  // namespace

bool WideInferenceAvailable() {
#ifdef CABLESSAIL_INFER_AVX2
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

template <typename Scalar>
void Evaluate(const Mlp<Scalar>& net, const Eigen::Ref<const typename Mlp<Scalar>::Matrix>& x,
              typename Mlp<Scalar>::Matrix& y, InferPath path) {
  const auto& sizes = net.layer_sizes();
  if (x.rows() != sizes.front())
    throw std::invalid_argument("Evaluate: input rows do not match the network");
  y.resize(sizes.back(), x.cols());
  if (x.cols() == 0) return;
  const bool wide = path != InferPath::kNarrow && WideInferenceAvailable();
  std::vector<Scalar> storage;
  const auto layers = Pack(net, wide ? kRows32 : kRows16, storage);
  // one aligned block of kInferLanes scalars per node
  struct alignas(32) Block {
    Scalar lanes[kInferLanes];
  };
  const int width = *std::max_element(sizes.begin(), sizes.end());
  std::vector<Block> a(width), b(width);
  const Batch<Scalar> batch{layers.data(),
                            static_cast<int>(layers.size()),
                            sizes.front(),
                            sizes.back(),
                            x.data(),
                            static_cast<long>(x.outerStride()),
                            static_cast<long>(x.cols()),
                            y.data(),
                            a.front().lanes,
                            b.front().lanes};
#ifdef CABLESSAIL_INFER_AVX2
  if (wide) return Run32(batch);
#endif
  Run16(batch);
}

template void Evaluate<float>(const Mlp<float>&, const Eigen::Ref<const Mlp<float>::Matrix>&,
                              Mlp<float>::Matrix&, InferPath);
template void Evaluate<double>(const Mlp<double>&, const Eigen::Ref<const Mlp<double>::Matrix>&,
                               Mlp<double>::Matrix&, InferPath);

}  // namespace cablessail::engine::nn
