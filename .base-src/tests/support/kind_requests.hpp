// Helpers for kind tests: a job request through the same envelope/validation path as POST /v1/jobs.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <string>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"

namespace cablessail::testing {

// Path → message of each violation of a request (empty if it is valid); a failure must be a 422.
inline std::map<std::string, std::string> ErrorsOf(const nlohmann::json& request) {
  auto parsed = jobs::ParseJobRequest(request, jobs::BuiltinKinds());
  std::map<std::string, std::string> out;
  if (auto* p = std::get_if<jobs::Problem>(&parsed)) {
    EXPECT_EQ(jobs::StoredStatus(p->code), 422);
    for (const auto& e : p->errors) out[e.path] = e.message;
  }
  return out;
}
inline std::map<std::string, std::string> ErrorsOf(const char* request) {
  return ErrorsOf(nlohmann::json::parse(request));
}

}  // namespace cablessail::testing
