// Scrambled Sobol' points and the Saltelli A/B/AB_i design (see sequences.hpp).
#include "engine/stats/sequences.hpp"

#include <boost/random/sobol.hpp>
#include <random>
#include <stdexcept>

namespace cablessail::engine::stats {

std::vector<std::vector<double>> ScrambledSobolPoints(int dims, std::uint64_t first, int count,
                                                      std::uint64_t seed) {
  if (dims < 1 || dims > kMaxSobolDimensions || count < 0) {
    throw std::invalid_argument("ScrambledSobolPoints: dims must be 1..64 and count >= 0");
  }
  // One shift word per dimension from a fixed 64-bit Mersenne Twister (fully specified by the
  // standard, so a seed scrambles alike on every platform).
  std::mt19937_64 rng(seed ^ 0x5851f42d4c957f2dULL);
  std::vector<std::uint64_t> shift(dims);
  for (auto& s : shift) s = rng();
  // Boost's engine starts at point 1 (it skips the all-zero point 0, whose shifted image is the
  // shift itself); point 0 is put back so that points 0 .. 2^m − 1 form a net.
  boost::random::sobol sobol(static_cast<std::size_t>(dims));
  if (first > 0) sobol.seed(first - 1);
  std::vector<std::vector<double>> points(count, std::vector<double>(dims));
  for (int i = 0; i < count; ++i) {
    const bool zero_point = first == 0 && i == 0;
    for (int k = 0; k < dims; ++k) {
      const std::uint64_t x =
          (zero_point ? std::uint64_t{0} : static_cast<std::uint64_t>(sobol())) ^ shift[k];
      points[i][k] = (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53;
    }
  }
  return points;
}

std::vector<std::vector<double>> SaltelliDesign(int dims, std::uint64_t first_base, int base_count,
                                                std::uint64_t seed) {
  if (2 * dims > kMaxSobolDimensions) {
    throw std::invalid_argument("SaltelliDesign: at most 32 dimensions");
  }
  const auto ab = ScrambledSobolPoints(2 * dims, first_base, base_count, seed);
  std::vector<std::vector<double>> rows;
  rows.reserve(static_cast<size_t>(base_count) * (dims + 2));
  for (const auto& p : ab) {
    const std::vector<double> a(p.begin(), p.begin() + dims), b(p.begin() + dims, p.end());
    rows.push_back(a);
    rows.push_back(b);
    for (int i = 0; i < dims; ++i) {
      std::vector<double> abi = a;
      abi[i] = b[i];
      rows.push_back(std::move(abi));
    }
  }
  return rows;
}

}  // namespace cablessail::engine::stats
