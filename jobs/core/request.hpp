// The job request envelope {kind, spec, name?, tags?}, shared by POST /v1/jobs and `cablessail
// run`.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "jobs/core/kind.hpp"
#include "jobs/core/problem.hpp"
#include "jobs/core/work_budget.hpp"

namespace cablessail::jobs {

struct JobRequest {
  const JobKind* kind = nullptr;
  json spec;  // normalised: defaults filled, presets expanded
  std::string spec_hash;
  std::optional<std::string> name;
  std::vector<std::string> tags;
  std::string request_hash;  // sha256 of the canonical request as sent (for Idempotency-Key)
};

// The envelope fields shared with sweep requests: "kind" (must be registered; nullptr and an
// error otherwise) and "name"/"tags" (appending errors at /name, /tags/i).
const JobKind* FindKindField(const json& body, const KindRegistry& kinds,
                             engine::FieldErrors& errors);
void ParseNameAndTags(const json& body, std::optional<std::string>& name,
                      std::vector<std::string>& tags, engine::FieldErrors& errors);

// Checks the envelope, finds the kind, validates and normalises the spec. Error paths are JSON
// pointers into the request body ("/spec/x/3").
// `limits`: the server's work limits (jobs/core/work_budget.hpp).
std::variant<JobRequest, Problem> ParseJobRequest(const json& body, const KindRegistry& kinds,
                                                  const WorkLimits& limits = {});

}  // namespace cablessail::jobs
