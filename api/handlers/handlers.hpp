// The API's handlers, plain functions of one Call, grouped by resource (one file each):
//   jobs.cpp      submit, list, get, cancel, edit (PATCH), the reproducing request
//   results.cpp   a job's result: ETag, Range, ?table= (JSON or CSV)
//   predict.cpp   what a succeeded nn_fk or fk_poly job's model predicts for new inputs
//   sweeps.cpp    submit, list, get, table (JSON, CSV), cancel, retry, extend
//   team.cpp      compare, audit, whoami
//   kinds.cpp     kinds, one kind, presets
//   service.cpp   healthz, metrics, the OpenAPI document
// The dashboard's files answer after the route table (api/static_assets.hpp). The routes that
// reach these are in api/routes.cpp; by the time a handler runs, the middleware chain has set
// call.who and, on a JSON route, call.body.
#pragma once

#include <optional>
#include <set>
#include <string>

#include "api/call.hpp"

namespace cablessail::api::handlers {

// jobs.cpp
void SubmitJob(Call& call);
void ListJobs(Call& call);
void GetJob(Call& call);
void CancelJob(Call& call);
void PatchJob(Call& call);
void GetJobRequest(Call& call);
// results.cpp
void GetJobResult(Call& call);
// predict.cpp
void PredictJob(Call& call);
// sweeps.cpp
void SubmitSweep(Call& call);
void ListSweeps(Call& call);
void GetSweep(Call& call);
void GetSweepTable(Call& call);
void GetSweepTableCsv(Call& call);
void GetSweepStatistics(Call& call);
void CancelSweep(Call& call);
void RetrySweep(Call& call);
void ExtendSweep(Call& call);
// team.cpp
void CompareJobs(Call& call);
void ListAudit(Call& call);
void WhoAmI(Call& call);
// kinds.cpp
void ListKinds(Call& call);
void GetKind(Call& call);
void ListPresets(Call& call);
// service.cpp
void Healthz(Call& call);
void Metrics(Call& call);
void OpenApi(Call& call);

// Shared by the files above (common.cpp).
// The job with its ETag (and Retry-After while it is live).
void SendJob(Call& call, int status, const jobs::JobRecord& job);
void NotFoundJob(Call& call, const std::string& id);
void NotOwner(Call& call, const std::string& id);
// The optional Idempotency-Key header; false when it was invalid (and answered).
bool ReadIdempotencyKey(Call& call, std::optional<std::string>& key);
// Appends an error for each query parameter not in `known`.
void UnknownParams(const Call& call, const std::set<std::string>& known,
                   engine::FieldErrors& errors);
// Link: <the same query with ?cursor=cursor>; rel="next" (RFC 8288), beside next_cursor.
void SetNextLink(Call& call, const std::string& cursor);
// 422 "invalid query parameters" with the errors.
void InvalidQuery(Call& call, engine::FieldErrors errors);

}  // namespace cablessail::api::handlers
