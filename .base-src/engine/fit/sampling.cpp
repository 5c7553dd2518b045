#include "engine/fit/sampling.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include "engine/common/named_enum.hpp"

namespace cablessail::engine {
namespace {

// 53 random bits → [0, 1), the same on every platform.
double Unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

namespace {
constexpr NamedEnum<Spacing, 4> kSpacingNames({{{Spacing::kUniform, "uniform"},
                                                {Spacing::kChebyshev, "chebyshev"},
                                                {Spacing::kUniformRandom, "uniform_random"},
                                                {Spacing::kChebyshevRandom, "chebyshev_random"}}});
static_assert(kSpacingNames.IsDense());
}  // namespace

bool ParseSpacing(std::string_view name, Spacing& out) {
  const auto spacing = kSpacingNames.Parse(name);
  if (spacing) out = *spacing;
  return spacing.has_value();
}

std::string_view SpacingName(Spacing spacing) { return kSpacingNames.Name(spacing); }

std::vector<double> ChebyshevNodes(double a, double b, int n) {
  std::vector<double> x;
  x.reserve(n > 0 ? n : 0);
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int k = 1; k <= n; ++k) {
    x.push_back(mid + half * std::cos((2.0 * k - 1.0) * std::numbers::pi / (2.0 * n)));
  }
  return x;
}

std::vector<double> UniformNodes(double a, double b, int n) {
  std::vector<double> x;
  if (n <= 0) return x;
  if (n == 1) return {0.5 * (a + b)};
  x.reserve(n);
  for (int k = 0; k < n; ++k) x.push_back(a + (b - a) * k / (n - 1));
  x.back() = b;  // exact end point despite rounding
  return x;
}

std::vector<double> UniformRandom(double a, double b, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> x;
  x.reserve(n > 0 ? n : 0);
  for (int k = 0; k < n; ++k) x.push_back(a + (b - a) * Unit(rng));
  return x;
}

std::vector<double> ChebyshevRandom(double a, double b, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> x;
  x.reserve(n > 0 ? n : 0);
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  for (int k = 0; k < n; ++k) x.push_back(mid + half * std::cos(std::numbers::pi * Unit(rng)));
  return x;
}

std::vector<double> SamplePoints(Spacing spacing, double a, double b, int n, std::uint64_t seed) {
  switch (spacing) {
    case Spacing::kUniform:
      return UniformNodes(a, b, n);
    case Spacing::kChebyshev:
      return ChebyshevNodes(a, b, n);
    case Spacing::kUniformRandom:
      return UniformRandom(a, b, n, seed);
    case Spacing::kChebyshevRandom:
      return ChebyshevRandom(a, b, n, seed);
  }
  return {};
}

}  // namespace cablessail::engine
