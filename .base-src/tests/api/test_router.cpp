// The route table on its own: templates, 404 vs 405 with Allow, HEAD on GET routes, and the
// problem → status mapping the server answers with.
#include <gtest/gtest.h>

#include "api/http_problem.hpp"
#include "api/router.hpp"

namespace cablessail::api {
namespace {

void Nothing(Call&) {}

Router Table() {
  Router r;
  r.Add("GET", "/v1/jobs/{id}", Access::kReader, Nothing);
  r.Add("PATCH", "/v1/jobs/{id}", Access::kWriter, Nothing, kJsonBody);
  r.Add("POST", "/v1/jobs/{id}/cancel", Access::kWriter, Nothing);
  return r;
}

TEST(Router, MatchesTemplatesAndTellsNotFoundFromMethodNotAllowed) {
  const Router r = Table();
  auto m = r.Find("GET", "/v1/jobs/j01ab-c_d");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.route->name, "/v1/jobs/{id}");
  EXPECT_EQ(m.params, std::vector<std::string>{"j01ab-c_d"});
  EXPECT_EQ(r.Find("HEAD", "/v1/jobs/x").route, m.route);  // HEAD is GET without the body
  EXPECT_EQ(r.Find("PATCH", "/v1/jobs/x").route->flags, kJsonBody);

  m = r.Find("DELETE", "/v1/jobs/x");  // the path exists with other methods: 405
  EXPECT_EQ(m.route, nullptr);
  EXPECT_EQ(m.allow, "GET, HEAD, PATCH");
  EXPECT_TRUE(m.params.empty());

  for (const char* path : {"/v1/jobs/a.b", "/v1/jobs/", "/v1/jobs/x/y", "v1/jobs/x", ""}) {
    m = r.Find("GET", path);  // no route has the path: 404 (empty Allow)
    EXPECT_EQ(m.route, nullptr) << path;
    EXPECT_EQ(m.allow, "") << path;
  }
  EXPECT_EQ(r.Find("GET", "/v1/jobs/" + std::string(64, 'a')).params.size(), 1u);
  EXPECT_EQ(r.Find("GET", "/v1/jobs/" + std::string(65, 'a')).route, nullptr);
}

TEST(HttpProblem, StatusesAndBodies) {
  EXPECT_EQ(HttpStatus(jobs::Code::kUnprocessable), 422);
  EXPECT_EQ(HttpStatus(jobs::Code::kInsufficientStorage), 507);
  EXPECT_EQ(HttpStatus(HttpCode::kMethodNotAllowed), 405);
  EXPECT_EQ(HttpStatus(HttpCode::kRangeNotSatisfiable), 416);
  const json p = MakeHttpProblem(HttpCode::kTooManyRequests, "slow down").ToJson();
  EXPECT_EQ(p.dump(),
            R"({"detail":"slow down","errors":[],"status":429,"title":"Too many requests",)"
            R"("type":"urn:cablessail:problem:too-many-requests"})");
  EXPECT_EQ(ProblemJsonForStatus(431, "x")["type"], "urn:cablessail:problem:headers-too-large");
  EXPECT_EQ(ProblemJsonForStatus(404, "x")["type"], "urn:cablessail:problem:not-found");
  EXPECT_EQ(ProblemJsonForStatus(408, "x")["status"], 500);  // no problem type: internal
}

}  // namespace
}  // namespace cablessail::api
