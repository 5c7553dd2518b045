// The HTTP request series of /metrics: requests by route template, method and status, and the
// latency histogram by route and method. The job service's own series are jobs::Metrics'.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "jobs/queue/metrics.hpp"

namespace cablessail::api {

class RequestMetrics {
 public:
  // `seconds`: time from the request's dispatch to its response being ready.
  void Observe(const std::string& route, const std::string& method, int status,
               double seconds = 0.0);
  // cablessail_http_requests_total and cablessail_http_request_duration_seconds.
  std::string Render() const;

  // Request latencies: 100 µs to 10 s.
  static constexpr std::array<double, 14> kBuckets = {
      0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 1.0, 2.5, 10.0};

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, std::uint64_t> requests_;
  std::map<std::pair<std::string, std::string>, jobs::Histogram<kBuckets.size()>> latencies_;
};

// Methods kept as metric labels; anything else counts as "other", so a client cannot grow the
// exposition with made-up methods.
std::string MethodLabel(const std::string& method);

}  // namespace cablessail::api
