// Small HTTP helpers shared by the tests that drive a real server (tests/api).
#pragma once

#include <httplib.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>

#include "tests/support/sanitizer_scale.hpp"

namespace cablessail::testing {

// A quick job: a line fitted at orders 1 and 2.
inline const nlohmann::json kSmallFit = {
    {"kind", "poly_fit"},
    {"spec", {{"x", {0, 1, 2, 3, 4}}, {"y", {{"a", {1, 3, 5, 7, 9}}}}, {"orders", {1, 2}}}}};

inline httplib::Result Post(httplib::Client& c, const std::string& path, const nlohmann::json& body,
                            httplib::Headers headers = {}) {
  return c.Post(path.c_str(), headers, body.dump(), "application/json");
}

inline nlohmann::json Body(const httplib::Result& r) { return nlohmann::json::parse(r->body); }

// Polls `path` (a job or a sweep) until its state is one of `states` or `limit` (scaled by
// kDeadlineFactor) passes; returns the last resource read.
inline nlohmann::json WaitForState(httplib::Client& c, const std::string& path,
                                   const std::set<std::string>& states,
                                   std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit * kDeadlineFactor;
  nlohmann::json last;
  for (;;) {
    auto r = c.Get(path.c_str());
    if (r && r->status == 200) {
      last = Body(r);
      if (states.count(last["state"].get<std::string>())) return last;
    }
    if (std::chrono::steady_clock::now() > until) return last;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

inline nlohmann::json WaitFor(httplib::Client& c, const std::string& id,
                              const std::set<std::string>& states,
                              std::chrono::milliseconds limit = std::chrono::seconds(30)) {
  return WaitForState(c, "/v1/jobs/" + id, states, limit);
}

}  // namespace cablessail::testing
