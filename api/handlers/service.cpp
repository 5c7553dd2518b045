// The service itself: health, Prometheus metrics, the OpenAPI document.
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"
#include "api/request_metrics.hpp"
#include "jobs/queue/metrics.hpp"

namespace cablessail::api::handlers {

void Healthz(Call& call) {
  auto& store = call.service().store();
  const auto counts = store.CountByState();
  const bool disk_full = store.disk_full();
  SendJson(call.res, 200,
           {{"status", disk_full ? "degraded" : "ok"},
            {"disk_full", disk_full},
            {"engine_version", jobs::EngineVersion()},
            {"schema_version", store.schema_version()},
            {"workers", call.service().worker_count()},
            {"queue_depth", counts.at(std::string(jobs::StateName(jobs::JobState::kQueued)))}});
}

// The job service's series around the HTTP ones, in the order the exposition always had. An admin
// (or, with auth off or --metrics-open, anyone) sees the totals and the server's own series; any
// other token only its project's jobs, labelled with it: the totals, the request counts by route
// and the store's activity would tell one project what the others do.
void Metrics(Call& call) {
  auto& service = call.service();
  call.res.status = 200;
  if (!call.who.Has(jobs::Role::kAdmin)) {
    const std::string project = call.who.home_project();
    call.res.set_content(jobs::Metrics::RenderJobGauges(
                             service.store().CountByState(jobs::Scope::Project(project)), project) +
                             service.metrics().RenderJobDurations(project),
                         "text/plain; version=0.0.4");
    return;
  }
  call.res.set_content(jobs::Metrics::RenderJobGauges(service.store().CountByState()) +
                           call.api.requests.Render() + service.metrics().RenderJobDurations() +
                           jobs::RenderProcessMetrics() +
                           jobs::RenderStoreStats(service.store().Stats()),
                       "text/plain; version=0.0.4");
}

void OpenApi(Call& call) { SendJson(call.res, 200, call.api.openapi); }

}  // namespace cablessail::api::handlers
