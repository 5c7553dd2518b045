#include "jobs/queue/stored_results.hpp"

#include <cstdio>

namespace cablessail::jobs {

std::optional<json> StoreResults::Find(const std::string& spec_hash) const {
  try {
    auto found = store_.FindReusable(spec_hash, EngineVersion(), project_);
    if (!found) return std::nullopt;
    return json::parse(found->result);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cablessail: reading a stored result failed (computing it): %s\n",
                 e.what());
    return std::nullopt;
  }
}

}  // namespace cablessail::jobs
