// `cablessail token create` on a server's database (CABLESSAIL_BINARY, the binary under test):
// the secret of a new token, for tests that run a server with auth.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cablessail::testing {

inline std::string CreateToken(const std::string& db, const std::string& user,
                               const std::string& project, const std::string& role) {
  const std::string cmd = std::string(CABLESSAIL_BINARY) + " token create --db " + db + " --user " +
                          user + " --project " + project + " --role " + role + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  EXPECT_EQ(pclose(p), 0);
  return out.substr(0, out.find('\n'));
}

}  // namespace cablessail::testing
