// The route table: every route the API answers, in matching order, with who may call it and what
// the middleware chain does for it (api/middleware.hpp). tests/contract/test_openapi_routes.py
// reads the Add lines below and checks each is in /openapi.json.
#include "api/handlers/handlers.hpp"
#include "api/router.hpp"

namespace cablessail::api {

void AddRoutes(Router& r) {
  namespace h = handlers;
  using A = Access;
  // jobs
  r.Add("POST", "/v1/jobs", A::kWriter, h::SubmitJob, kRateLimited | kJsonBody);
  r.Add("GET", "/v1/jobs", A::kReader, h::ListJobs);
  r.Add("GET", "/v1/jobs/{id}", A::kReader, h::GetJob);
  r.Add("GET", "/v1/jobs/{id}/result", A::kReader, h::GetJobResult);
  // read-only (a reader may predict), but it computes: rate-limited like a submission
  r.Add("POST", "/v1/jobs/{id}/predict", A::kReader, h::PredictJob, kRateLimited | kJsonBody);
  r.Add("POST", "/v1/jobs/{id}/cancel", A::kWriter, h::CancelJob);
  r.Add("PATCH", "/v1/jobs/{id}", A::kWriter, h::PatchJob, kJsonBody);
  r.Add("GET", "/v1/jobs/{id}/request", A::kReader, h::GetJobRequest);
  // team
  r.Add("GET", "/v1/compare", A::kReader, h::CompareJobs);
  r.Add("GET", "/v1/audit", A::kAdmin, h::ListAudit);
  r.Add("GET", "/v1/whoami", A::kReader, h::WhoAmI);
  // kinds and presets
  r.Add("GET", "/v1/kinds", A::kReader, h::ListKinds);
  r.Add("GET", "/v1/kinds/{kind}", A::kReader, h::GetKind);
  r.Add("GET", "/v1/presets", A::kReader, h::ListPresets);
  // the service
  r.Add("GET", "/healthz", A::kOpen, h::Healthz);
  r.Add("GET", "/metrics", A::kMetrics, h::Metrics);
  r.Add("GET", "/openapi.json", A::kOpen, h::OpenApi);
  // sweeps
  r.Add("POST", "/v1/sweeps", A::kWriter, h::SubmitSweep, kSweepRateLimited | kJsonBody);
  r.Add("GET", "/v1/sweeps", A::kReader, h::ListSweeps);
  r.Add("GET", "/v1/sweeps/{id}", A::kReader, h::GetSweep);
  r.Add("GET", "/v1/sweeps/{id}/table", A::kReader, h::GetSweepTable);
  r.Add("GET", "/v1/sweeps/{id}/table.csv", A::kReader, h::GetSweepTableCsv);
  r.Add("GET", "/v1/sweeps/{id}/statistics", A::kReader, h::GetSweepStatistics);
  r.Add("POST", "/v1/sweeps/{id}/cancel", A::kWriter, h::CancelSweep);
  r.Add("POST", "/v1/sweeps/{id}/retry", A::kWriter, h::RetrySweep);
  r.Add("POST", "/v1/sweeps/{id}/extend", A::kWriter, h::ExtendSweep,
        kSweepRateLimited | kJsonBody);
}

}  // namespace cablessail::api
