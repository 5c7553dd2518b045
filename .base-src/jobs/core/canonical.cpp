#include "jobs/core/canonical.hpp"

#include <openssl/evp.h>
#include <openssl/sha.h>

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace cablessail::jobs {

// Numbers by value, not by spelling: 2, 2.0, 1e0 and 20e-1 are one double, so they must give one
// text. Integral values in the exactly representable range print as integers, -0 as 0, and every
// other double in its shortest round-trip form (nlohmann's dump). Keys are already sorted.
nlohmann::json CanonicalValue(const nlohmann::json& value) {
  using value_t = nlohmann::json::value_t;
  switch (value.type()) {
    case value_t::number_float: {
      const double d = value.get<double>();
      if (d == std::floor(d) && std::fabs(d) <= 9007199254740992.0) {
        return static_cast<std::int64_t>(d);
      }
      return d;
    }
    case value_t::number_unsigned: {
      const auto u = value.get<std::uint64_t>();
      if (u <= static_cast<std::uint64_t>(INT64_MAX)) return static_cast<std::int64_t>(u);
      return value;
    }
    case value_t::object: {
      nlohmann::json out = nlohmann::json::object();
      for (auto it = value.begin(); it != value.end(); ++it) out[it.key()] = CanonicalValue(*it);
      return out;
    }
    case value_t::array: {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& v : value) out.push_back(CanonicalValue(v));
      return out;
    }
    default:
      return value;
  }
}

std::string CanonicalJson(const nlohmann::json& value) { return CanonicalValue(value).dump(); }

// OpenSSL's SHA-256 (SHA-NI or AVX2 where the CPU has them: ~2 GB/s, about ten times a portable
// loop), so hashing a 27 MB result for its ETag costs milliseconds.
std::string Sha256Hex(std::string_view bytes) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1 ||
      length != SHA256_DIGEST_LENGTH) {
    throw std::runtime_error("SHA-256 failed in OpenSSL");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * SHA256_DIGEST_LENGTH);
  for (unsigned char b : digest) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0xf]);
  }
  return out;
}

std::string SpecHash(std::string_view kind, const nlohmann::json& normalized_spec) {
  return SpecHashOfCanonical(kind, CanonicalJson(normalized_spec));
}

std::string SpecHashOfCanonical(std::string_view kind, std::string_view canonical_spec) {
  std::string bytes(kind);
  bytes.push_back('\n');
  bytes += canonical_spec;
  return Sha256Hex(bytes);
}

}  // namespace cablessail::jobs
