// Identity for a team server: who is asking (a Principal), what they may see (a Scope), and API
// tokens. A token is 32 bytes from the kernel's CSPRNG (getrandom), shown once; the store keeps
// only its SHA-256. Authentication hashes the presented token, finds the record by that digest and
// compares the digests in constant time, so neither the token nor its hash leaks through timing.
// No HTTP here: api/ extracts the bearer token and maps the outcome to 401/403.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <variant>

#include "jobs/core/principal.hpp"

namespace cablessail::jobs {

class Store;

// A fresh token: the secret (shown once) and its record (hash only) for the store.
struct NewToken {
  std::string secret;
  TokenRecord record;
};
NewToken MakeToken(const std::string& user, const std::string& project, Role role);
std::string HashToken(std::string_view secret);
// Equal-length comparison whose time does not depend on where the inputs differ.
bool ConstantTimeEquals(std::string_view a, std::string_view b);
// `n` bytes from getrandom(2); throws if the kernel cannot supply them.
std::string RandomBytes(size_t n);
std::string Base64Url(std::string_view bytes);

enum class AuthError { kMissing, kUnknown, kRevoked };

// Resolves bearer tokens against the store, caching hits for `cache_s` seconds so an
// authenticated GET costs a hash and a map lookup, not a database read. A revocation (from
// `cablessail token revoke`, possibly another process) therefore takes effect within cache_s.
class Authenticator {
 public:
  Authenticator(Store& store, double cache_s) : store_(store), cache_s_(cache_s) {}
  std::variant<Principal, AuthError> Authenticate(std::string_view secret);

 private:
  struct Cached {
    TokenRecord record;
    std::chrono::steady_clock::time_point expires;
  };
  Store& store_;
  double cache_s_;
  std::mutex mutex_;
  std::unordered_map<std::string, Cached> cache_;  // by token hash
};

// Per-token token bucket for submissions: `rate_per_s` refill, `burst` capacity.
class RateLimiter {
 public:
  RateLimiter(double rate_per_s, double burst) : rate_(rate_per_s), burst_(burst) {}
  // 0 when allowed (and a token is taken); otherwise the seconds until one is available.
  double Take(const std::string& key);

 private:
  struct Bucket {
    double tokens;
    std::chrono::steady_clock::time_point last;
  };
  double rate_, burst_;
  std::mutex mutex_;
  std::unordered_map<std::string, Bucket> buckets_;
};

}  // namespace cablessail::jobs
