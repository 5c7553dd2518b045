#include "jobs/auth/auth.hpp"

#include <sys/random.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>

#include "jobs/core/canonical.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

std::string RandomBytes(size_t n) {
  std::string out(n, '\0');
  size_t got = 0;
  while (got < n) {
    const ssize_t r = getrandom(out.data() + got, n - got, 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("getrandom failed");
    }
    got += static_cast<size_t>(r);
  }
  return out;
}

std::string Base64Url(std::string_view bytes) {
  static constexpr char kB64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  unsigned val = 0;
  int bits = -6;
  for (unsigned char c : bytes) {
    val = (val << 8) + c;
    bits += 8;
    while (bits >= 0) {
      out.push_back(kB64[(val >> bits) & 0x3F]);
      bits -= 6;
    }
  }
  if (bits > -6) out.push_back(kB64[((val << 8) >> (bits + 8)) & 0x3F]);
  return out;
}

std::string HashToken(std::string_view secret) { return Sha256Hex(secret); }

bool ConstantTimeEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;  // lengths are public (both are hex digests)
  volatile unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff = diff | static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

NewToken MakeToken(const std::string& user, const std::string& project, Role role) {
  NewToken t;
  // 256 bits of secret; the prefix lets secret scanners recognise a leaked token.
  t.secret = "cst_" + Base64Url(RandomBytes(32));
  t.record.id = "tok_" + Base64Url(RandomBytes(9));
  t.record.hash = HashToken(t.secret);
  t.record.user = user;
  t.record.project = project;
  t.record.role = RoleName(role);
  t.record.created_at = Rfc3339Now();
  return t;
}

std::variant<Principal, AuthError> Authenticator::Authenticate(std::string_view secret) {
  if (secret.empty()) return AuthError::kMissing;
  const std::string hash = HashToken(secret);
  const auto now = std::chrono::steady_clock::now();
  std::optional<TokenRecord> record;
  {
    std::lock_guard lock(mutex_);
    if (auto it = cache_.find(hash); it != cache_.end()) {
      if (it->second.expires > now) {
        record = it->second.record;
      } else {
        cache_.erase(it);
      }
    }
  }
  if (!record) {
    record = store_.FindToken(hash);
    if (!record) return AuthError::kUnknown;
    if (cache_s_ > 0) {
      std::lock_guard lock(mutex_);
      if (cache_.size() > 10000) cache_.clear();  // bounded: only real tokens get here
      cache_[hash] = {*record,
                      now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(cache_s_))};
    }
  }
  if (!ConstantTimeEquals(record->hash, hash)) return AuthError::kUnknown;
  if (record->revoked_at) return AuthError::kRevoked;
  const auto role = RoleFromString(record->role);
  if (!role) return AuthError::kUnknown;
  return Principal{record->user, record->project, *role, record->id};
}

double RateLimiter::Take(const std::string& key) {
  if (rate_ <= 0) return 0.0;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  auto [it, fresh] = buckets_.try_emplace(key, Bucket{burst_, now});
  Bucket& b = it->second;
  if (!fresh) {
    b.tokens =
        std::min(burst_, b.tokens + rate_ * std::chrono::duration<double>(now - b.last).count());
    b.last = now;
  }
  if (b.tokens >= 1.0) {
    b.tokens -= 1.0;
    return 0.0;
  }
  return (1.0 - b.tokens) / rate_;
}

}  // namespace cablessail::jobs
