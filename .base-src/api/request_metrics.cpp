#include "api/request_metrics.hpp"

#include <set>
#include <sstream>

namespace cablessail::api {

void RequestMetrics::Observe(const std::string& route, const std::string& method, int status,
                             double seconds) {
  std::lock_guard lock(mutex_);
  ++requests_[{route, method, status}];
  latencies_[{route, method}].Observe(kBuckets, seconds);
}

std::string RequestMetrics::Render() const {
  std::ostringstream out;
  std::lock_guard lock(mutex_);
  out << "# HELP cablessail_http_requests_total HTTP requests by route template and status.\n"
         "# TYPE cablessail_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    const auto& [route, method, status] = key;
    out << "cablessail_http_requests_total{route=\"" << jobs::EscapeLabel(route) << "\",method=\""
        << jobs::EscapeLabel(method) << "\",status=\"" << status << "\"} " << count << "\n";
  }
  out << "# HELP cablessail_http_request_duration_seconds Time to handle a request, by route "
         "template.\n# TYPE cablessail_http_request_duration_seconds histogram\n";
  for (const auto& [key, h] : latencies_) {
    jobs::RenderHistogram(out, "cablessail_http_request_duration_seconds",
                          "route=\"" + key.first + "\",method=\"" + key.second + "\"", kBuckets, h);
  }
  return out.str();
}

std::string MethodLabel(const std::string& method) {
  static const auto& kKnown =
      *new const std::set<std::string>{"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS", "PATCH"};
  return kKnown.count(method) ? method : "other";
}

}  // namespace cablessail::api
