// Wall-clock helpers and time-ordered ids shared by the store and the service.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

#include "jobs/store/store.hpp"

namespace cablessail::jobs {

double UnixNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string Rfc3339Now() {
  const auto now = std::chrono::system_clock::now();
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03dZ", buf, static_cast<int>(ms));
  return out;
}

// ULID-like: 48-bit millisecond time + 80 random bits in Crockford base32, so ids sort by
// creation time and never collide across processes.
std::string NewJobId() { return NewId('j'); }

std::string NewId(char prefix) {
  static constexpr char kAlphabet[] = "0123456789abcdefghjkmnpqrstvwxyz";
  thread_local std::mt19937_64 rng{std::random_device{}() ^
                                   (static_cast<std::uint64_t>(UnixNow() * 1e6) << 1)};
  const auto ms =
      static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count());
  std::string id(1, prefix);
  for (int shift = 45; shift >= 0; shift -= 5) id.push_back(kAlphabet[(ms >> shift) & 31]);
  const std::uint64_t r1 = rng(), r2 = rng();
  for (int i = 0; i < 8; ++i) id.push_back(kAlphabet[(r1 >> (5 * i)) & 31]);
  for (int i = 0; i < 8; ++i) id.push_back(kAlphabet[(r2 >> (5 * i)) & 31]);
  return id;
}

}  // namespace cablessail::jobs
