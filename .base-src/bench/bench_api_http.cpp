// Timing binary for the service benchmarks (driven by bench/http_bench.sh):
//   bench_api_http seed DB N          store N small poly_fit jobs (as succeeded) straight into DB
//   bench_api_http latency PORT N     submit N small poly_fit jobs one at a time and report the
//                                      submit-to-succeeded latency (polling every 0.2 ms)
//   bench_api_http list PORT N        time N GET /v1/jobs?limit=100 requests
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "jobs/store/store.hpp"

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

const char* kSmallFit =
    R"({"kind":"poly_fit","spec":{"x":[0,1,2,3,4],"y":{"a":[1,3,5,7,9]},"orders":[1,2]}})";

void Report(const char* what, std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[static_cast<size_t>(q * (ms.size() - 1))]; };
  std::printf("%s: n=%zu median=%.3f ms p90=%.3f ms p99=%.3f ms max=%.3f ms\n", what, ms.size(),
              at(0.5), at(0.9), at(0.99), ms.back());
}

int Seed(const std::string& db, int n) {
  cablessail::jobs::Store store(db, {.synchronous = "normal", .read_connections = 1});
  const auto start = Clock::now();
  // Eight writers so the store's group commit batches the inserts.
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int i = t; i < n; i += 8) {
        cablessail::jobs::NewJob job;
        job.kind = "poly_fit";
        job.spec = json::parse(kSmallFit)["spec"].dump();
        job.spec_hash = "seed";
        job.engine_version = "seed";
        job.tags = {i % 2 ? "odd" : "even"};
        job.timeout_s = 60;
        store.Insert(job);
      }
    });
  }
  for (auto& t : threads) t.join();
  std::printf("seeded %d jobs in %.1f s\n", n,
              std::chrono::duration<double>(Clock::now() - start).count());
  return 0;
}

// Seeds N jobs as above, then marks them succeeded with a poly_fit-sized result (~0.8 KB) whose
// slope is 1 + (seq % 1000) / 1000: a result filter `slope > 1.998` matches 0.1 % of the jobs.
int SeedResults(const std::string& db, int n) {
  if (Seed(db, n) != 0) return 1;
  cablessail::jobs::Connection c(db, false);
  const auto start = Clock::now();
  c.Exec("BEGIN");
  c.Exec(
      "UPDATE jobs SET state = 'succeeded', started_at = created_at, finished_at = created_at, "
      "progress = 1");
  c.Exec(
      "INSERT INTO results (job_seq, result) SELECT seq, json_object("
      "'best', json_object('a', 1), 'best_rule', 'lowest BIC on the fit data: n*ln(RSS/n) + "
      "(k+1)*ln(n)', 'engine_version', '0.1.0', 'fits', json_array(json_object('coefficients', "
      "json_array(0.9999999999999973, 1 + (seq % 1000) / 1000.0), 'condition_number', "
      "1.414213562373095, 'order', 1, 'r2', 1.0, 'rmse_fit', 1.9152553900923254e-15, "
      "'rmse_validation', NULL, 'y', 'a'), json_object('coefficients', json_array("
      "0.9999999999999967, 2.0000000000000027, -5.973121202813356e-16), 'condition_number', "
      "3.0819294787963853, 'order', 2, 'r2', 1.0, 'rmse_fit', 1.7791302319389974e-15, "
      "'rmse_validation', NULL, 'y', 'a')), 'slope', 1 + (seq % 1000) / 1000.0, 'spec_hash', "
      "'1e536dbc065528dda5e03207d456ba44d8a8be568a9f7d1eda3945fcd42081dc', 'summary', '2 fits of "
      "1 series on 5 points; best order a=1 (lowest BIC on the fit data)', 'wall_time_s', "
      "0.000147671) FROM jobs");
  // The result_numbers index, as the store fills it when a worker finishes a job.
  c.Exec(
      "INSERT OR IGNORE INTO result_numbers (pointer, value, job_seq) SELECT '/' || "
      "replace(replace(substr(t.fullkey, 3), '\"', ''), '.', '/'), CASE t.type WHEN 'true' THEN 1 "
      "WHEN 'false' THEN "
      "0 ELSE t.value END, r.job_seq FROM results r, json_tree(r.result) t WHERE t.type IN "
      "('integer', 'real', 'true', 'false') AND t.fullkey GLOB '$.[A-Za-z_\"]*' AND NOT "
      "t.fullkey GLOB '*[^A-Za-z0-9_.\"$]*'");
  c.Exec("COMMIT");
  std::printf("stored %d results in %.1f s\n", n,
              std::chrono::duration<double>(Clock::now() - start).count());
  return 0;
}

// Times N GETs of `target` (a path with query), with an optional bearer token.
int Search(int port, int n, const std::string& target, const std::string& token) {
  httplib::Client c("127.0.0.1", port);
  httplib::Headers h;
  if (!token.empty()) h.emplace("Authorization", "Bearer " + token);
  std::vector<double> ms;
  size_t items = 0;
  for (int i = 0; i < n; ++i) {
    const auto start = Clock::now();
    auto r = c.Get(target.c_str(), h);
    if (!r || r->status != 200) {
      return std::fprintf(stderr, "search failed: %s\n", r ? r->body.c_str() : "no answer"), 1;
    }
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    items = json::parse(r->body)["items"].size();
  }
  Report(("GET " + target + " (" + std::to_string(items) + " items)").c_str(), ms);
  return 0;
}

int Latency(int port, int n) {
  httplib::Client c("127.0.0.1", port);
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    const auto start = Clock::now();
    auto r = c.Post("/v1/jobs", kSmallFit, "application/json");
    if (!r || r->status != 202) return std::fprintf(stderr, "submit failed\n"), 1;
    const std::string path = "/v1/jobs/" + json::parse(r->body)["id"].get<std::string>();
    for (;;) {
      auto g = c.Get(path.c_str());
      if (g && json::parse(g->body)["state"] == "succeeded") break;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  Report("submit-to-succeeded", ms);
  return 0;
}

int List(int port, int n) {
  httplib::Client c("127.0.0.1", port);
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    const auto start = Clock::now();
    auto r = c.Get("/v1/jobs?limit=100");
    if (!r || r->status != 200) return std::fprintf(stderr, "list failed\n"), 1;
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  Report("GET /v1/jobs?limit=100", ms);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "seed") return Seed(argv[2], std::stoi(argv[3]));
  if (argc == 4 && std::string(argv[1]) == "latency")
    return Latency(std::stoi(argv[2]), std::stoi(argv[3]));
  if (argc == 4 && std::string(argv[1]) == "list")
    return List(std::stoi(argv[2]), std::stoi(argv[3]));
  if (argc == 4 && std::string(argv[1]) == "seed-results")
    return SeedResults(argv[2], std::stoi(argv[3]));
  if ((argc == 5 || argc == 6) && std::string(argv[1]) == "search") {
    return Search(std::stoi(argv[2]), std::stoi(argv[3]), argv[4], argc == 6 ? argv[5] : "");
  }
  std::fprintf(stderr,
               "usage: bench_api_http seed DB N | seed-results DB N | latency PORT N | list PORT N "
               "| search PORT N PATH?QUERY [TOKEN]\n");
  return 2;
}
