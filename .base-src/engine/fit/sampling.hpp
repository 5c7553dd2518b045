// Sample placement on an interval (thesis §3.2).
//   Chebyshev nodes (Eq 3.2):   x_k = (a+b)/2 + (b-a)/2 · cos((2k-1)π / (2n)),  k = 1..n
//   Chebyshev-random (Eq 3.3, garbled in the text; the standard form):
//                               x = (a+b)/2 + (b-a)/2 · cos(π·u),  u ~ U(0, 1)
//   Uniform grid and uniform-random as the baselines.
// Random draws use a fixed 64-bit Mersenne Twister and our own bits→[0,1) map, so a seed gives the
// same points on every platform (std::uniform_real_distribution is implementation-defined).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace cablessail::engine {

enum class Spacing { kUniform, kChebyshev, kUniformRandom, kChebyshevRandom };

// Parses "uniform" | "chebyshev" | "uniform_random" | "chebyshev_random"; false if unknown.
bool ParseSpacing(std::string_view name, Spacing& out);
std::string_view SpacingName(Spacing spacing);

// Chebyshev nodes of Eq 3.2 in the thesis' order (k = 1..n, so from near b down to near a).
std::vector<double> ChebyshevNodes(double a, double b, int n);
// n equally spaced points including both ends (n = 1 gives the midpoint).
std::vector<double> UniformNodes(double a, double b, int n);
std::vector<double> UniformRandom(double a, double b, int n, std::uint64_t seed);
std::vector<double> ChebyshevRandom(double a, double b, int n, std::uint64_t seed);

// Dispatches on `spacing`; the seed only matters for the random ones.
std::vector<double> SamplePoints(Spacing spacing, double a, double b, int n, std::uint64_t seed);

}  // namespace cablessail::engine
