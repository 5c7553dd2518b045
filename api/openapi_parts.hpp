// Building blocks of the OpenAPI document (api/openapi.cpp: jobs, kinds, service routes;
// api/openapi_sweeps.cpp: sweeps and the team routes). Internal to api/.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "jobs/core/kind.hpp"

namespace cablessail::api::openapi {

using jobs::json;

inline json Ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

inline json Str(const std::string& description) {
  return {{"type", "string"}, {"description", description}};
}

inline json JsonContent(const json& schema, const json& examples = nullptr) {
  json media = {{"schema", schema}};
  if (examples.is_object() && !examples.empty()) media["examples"] = examples;
  return {{"application/json", media}};
}

inline json JsonResponse(const std::string& description, const json& schema,
                         const json& examples = nullptr) {
  return {{"description", description}, {"content", JsonContent(schema, examples)}};
}

inline json ProblemResponse(const std::string& description) {
  return {{"description", description},
          {"content", {{"application/problem+json", {{"schema", Ref("Problem")}}}}}};
}

inline json Param(const std::string& name, const std::string& in, const json& schema,
                  const std::string& description, bool required) {
  return {{"name", name},
          {"in", in},
          {"required", required},
          {"schema", schema},
          {"description", description}};
}

// `parameters` is a vector, not a json: `{Param(...)}` as a json would be the parameter object
// itself under clang (a one-element braced list of a json copies it) and an array under GCC.
inline json Operation(const std::string& id, const std::string& summary, json responses,
                      std::vector<json> parameters = {}) {
  json op = {{"operationId", id}, {"summary", summary}, {"responses", std::move(responses)}};
  if (!parameters.empty()) op["parameters"] = std::move(parameters);
  return op;
}

// An id in a path: what the router matches ({...} is one segment of [A-Za-z0-9_-]{1,64}).
inline json IdParam(const std::string& what) {
  return Param("id", "path", {{"type", "string"}, {"pattern", "^[A-Za-z0-9_-]{1,64}$"}}, what,
               true);
}

inline json IfNoneMatchParam() {
  return Param(
      "If-None-Match", "header", {{"type", "string"}},
      "ETags from earlier responses (a list; W/ tags and * too, RFC 9110 weak comparison): "
      "one matching now gives 304 with no body",
      false);
}

inline json IdempotencyKeyParam(const std::string& what) {
  return Param("Idempotency-Key", "header",
               {{"type", "string"}, {"minLength", 1}, {"maxLength", 200}},
               "Same key + same body → the same " + what + " (200); another body → 422", false);
}

// Sweep schemas (Sweep, SweepRequest, SweepTable, ...) and the team documents (WhoAmI, ...).
void AddSweepSchemas(json& schemas);
void AddTeamSchemas(json& schemas);
// /v1/sweeps..., and PATCH /v1/jobs/{id}, /v1/jobs/{id}/request, /v1/compare, /v1/audit,
// /v1/whoami.
void AddSweepPaths(json& paths);
// A sample axis' distribution (SweepDistribution), the statistics document (SweepStatistics) and
// GET /v1/sweeps/{id}/statistics (api/openapi_statistics.cpp).
void AddStatisticsSchemas(json& schemas);
void AddStatisticsPaths(json& paths);
void AddTeamPaths(json& paths);
// POST /v1/jobs/{id}/predict and its PredictRequest and Prediction (api/openapi_predict.cpp).
void AddPredictSchemas(json& schemas);
void AddPredictPaths(json& paths);
// The response headers the server sets (api/openapi_headers.cpp), on every operation in `paths`.
void AddResponseHeaders(json& paths);

}  // namespace cablessail::api::openapi
