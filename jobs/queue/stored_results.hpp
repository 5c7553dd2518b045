// The store behind RunContext::stored_results: a design_search asks it for a stored succeeded
// job of its own project with an evaluation's spec hash and this engine version before running
// that evaluation (jobs/core/kind.hpp).
#pragma once

#include <string>

#include "jobs/core/kind.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::jobs {

class StoreResults final : public StoredResults {
 public:
  StoreResults(Store& store, std::string project) : store_(store), project_(std::move(project)) {}
  // A result that cannot be read (database busy, artifact missing, bad JSON) is not reused: the
  // caller computes it again.
  std::optional<json> Find(const std::string& spec_hash) const override;

 private:
  Store& store_;
  std::string project_;
};

}  // namespace cablessail::jobs
