// Low-discrepancy points on the unit cube for sampling sweeps.
//   Scrambled Sobol': Boost.Random's Sobol' sequence (Joe–Kuo direction numbers, Gray-code
//   order, which skips the all-zero point) with a seeded random digital shift: every coordinate's
//   64-bit integer is XORed with one random word per dimension. The shift keeps the net property
//   (each block of 2^m points stays a (t, m, s)-net) and makes the estimate's error random, so
//   repeats with different seeds give an error bar. (Boost 1.74 has no Owen scrambling; this is
//   the digital shift, not Owen's nested permutation.)
//   Saltelli design (Saltelli et al. 2010): one 2d-dimensional scrambled Sobol' point per base
//   sample j gives A_j (first d coordinates) and B_j (last d); the design lays out d + 2 rows per
//   base sample, in order A_j, B_j, AB_j^(1), ..., AB_j^(d), where AB^(i) is A with column i
//   taken from B. Row k is base sample k / (d+2), role k % (d+2).
// Coordinates lie in the open interval (0, 1) (cell midpoints of 2^-53), so inverse CDFs are
// finite.
#pragma once

#include <cstdint>
#include <vector>

namespace cablessail::engine::stats {

// The most dimensions a scrambled Sobol' point may have here (the Saltelli design uses 2d).
constexpr int kMaxSobolDimensions = 64;

// Points first .. first+count-1 of the scrambled sequence, each a row of `dims` coordinates.
std::vector<std::vector<double>> ScrambledSobolPoints(int dims, std::uint64_t first, int count,
                                                      std::uint64_t seed);

// The rows of base samples first_base .. first_base+base_count-1: base_count · (dims + 2) rows.
std::vector<std::vector<double>> SaltelliDesign(int dims, std::uint64_t first_base, int base_count,
                                                std::uint64_t seed);

}  // namespace cablessail::engine::stats
