// The API's HTTP rules against a real server and SQLite file (issue 26): where= pointers checked
// against the kinds' schemas, If-Match and If-None-Match as RFC 9110 reads them, gzip with its
// own ETag, ?table= caching, Link headers beside next_cursor, sweeps' created_by, the presets
// against their own schema, the response headers the OpenAPI document declares, and CSV answers.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "jobs/core/schema.hpp"
#include "tests/support/http_client.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

using nlohmann::json;
using testing::Body;
using testing::kSmallFit;
using testing::Post;
using testing::ServerProcess;
using testing::WaitFor;

class ContractRules : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  ServerProcess server{dir.File("rules.db")};
  httplib::Client c = server.Client();

  std::string SubmitFit() {
    auto r = Post(c, "/v1/jobs", kSmallFit);
    EXPECT_EQ(r->status, 202);
    return Body(r)["id"];
  }
  httplib::Result Get(const std::string& path, const httplib::Headers& headers = {}) {
    return c.Get(path.c_str(), headers);
  }
};

// The errors' paths of a problem answer.
std::vector<std::string> ErrorPaths(const httplib::Result& r) {
  std::vector<std::string> paths;
  const json body = Body(r);
  for (const auto& e : body["errors"]) paths.push_back(e["path"]);
  return paths;
}

// A poly_fit sweep over the order of its one fit.
json FitSweep(const std::vector<int>& orders) {
  json base = kSmallFit["spec"];
  base["orders"] = {1};
  return {{"kind", "poly_fit"},
          {"base", base},
          {"axes", {{{"path", "/orders/0"}, {"values", orders}}}}};
}

TEST_F(ContractRules, AWherePointerNoSchemaCanHaveIs422) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});
  const std::vector<std::string> refused = {
      // no kind has it
      "/v1/jobs?where=%2Fspec%2Fno_such_field%3D1",
      "/v1/jobs?where=%2Fresult%2Fno_such_field%3E1",
      // mission_check's spacecraft has no "nmae"
      "/v1/jobs?kind=mission_check&where=%2Fspec%2Fspacecraft%2Fnmae%3D%22x%22",
      // poly_fit has no spacecraft (mission_check has)
      "/v1/jobs?kind=poly_fit&where=%2Fspec%2Fspacecraft%2Fpreset%3D%22solar_cruiser%22",
  };
  for (const auto& path : refused) {
    auto r = Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 422) << path << " " << r->body;
    EXPECT_EQ(ErrorPaths(r), std::vector<std::string>{"/query/where"}) << path;
  }
  // Pointers the schemas have still filter (the fit's order 1 r2 is 1).
  auto kept = Get("/v1/jobs?kind=poly_fit&where=%2Fresult%2Ffits%2F0%2Fr2%3E0.5");
  ASSERT_EQ(kept->status, 200) << kept->body;
  EXPECT_EQ(Body(kept)["items"].size(), 1u);
  EXPECT_EQ(Get("/v1/jobs?where=%2Fspec%2Fspacecraft%2Fpreset%3D%22solar_cruiser%22")->status, 200);
}

// httplib drops a header with an empty value before the handler, so "If-Match:" itself reads as
// none; every value that is not * or a list of ETags is a 400 instead of a silent no-condition.
TEST_F(ContractRules, AnIfMatchThatIsNoEtagListIs400AndChangesNothing) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});  // the ETag moves with the state: read it once the job is done
  const std::string path = "/v1/jobs/" + id;
  const std::string etag = Get(path)->get_header_value("ETag");
  const auto patch = [&](const std::string& if_match, const std::string& note) {
    return c.Patch(path.c_str(), {{"If-Match", if_match}}, json{{"note", note}}.dump(),
                   "application/json");
  };
  for (const std::string& bad :
       std::vector<std::string>{"not-a-tag", "\"unclosed", ",", "*, " + etag}) {
    auto r = patch(bad, "x");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << bad << " " << r->body;
    EXPECT_EQ(ErrorPaths(r), std::vector<std::string>{"/headers/If-Match"}) << bad;
  }
  EXPECT_TRUE(Body(Get(path))["note"].is_null());
  // A list holding the current ETag matches; "*" matches any current job (RFC 9110 §13.1.1).
  EXPECT_EQ(patch("\"old.1\", " + etag, "y")->status, 200);
  EXPECT_EQ(patch("\"old.1\", " + etag, "z")->status, 412) << "the tag is stale now";
  EXPECT_EQ(patch("*", "z")->status, 200);
  EXPECT_EQ(Body(Get(path))["note"], "z");
}

TEST_F(ContractRules, IfNoneMatchTakesListsWeakTagsAndStar) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});
  for (const std::string& path : {"/v1/jobs/" + id, "/v1/jobs/" + id + "/result"}) {
    const std::string etag = Get(path)->get_header_value("ETag");
    ASSERT_FALSE(etag.empty()) << path;
    const std::string bare = etag.rfind("W/", 0) == 0 ? etag.substr(2) : etag;
    for (const std::string& header : {"\"nope\", " + etag, "W/" + bare, std::string("*")}) {
      auto r = Get(path, {{"If-None-Match", header}});
      EXPECT_EQ(r->status, 304) << path << " If-None-Match: " << header;
      EXPECT_TRUE(r->body.empty());
    }
    EXPECT_EQ(Get(path, {{"If-None-Match", "\"nope\""}})->status, 200) << path;
  }
}

TEST_F(ContractRules, GzipAnswersVaryAndCarryTheirOwnEtag) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});
  for (const std::string& path : {"/v1/jobs/" + id, "/v1/jobs/" + id + "/result"}) {
    auto plain = Get(path);
    const std::string etag = plain->get_header_value("ETag");
    EXPECT_NE(plain->get_header_value("Vary").find("Accept-Encoding"), std::string::npos) << path;
    auto gz = Get(path, {{"Accept-Encoding", "gzip"}});
    ASSERT_EQ(gz->get_header_value("Content-Encoding"), "gzip") << path;
    EXPECT_EQ(gz->body, plain->body) << "httplib's client decompresses";
    EXPECT_NE(gz->get_header_value("Vary").find("Accept-Encoding"), std::string::npos) << path;
    const std::string gz_etag = gz->get_header_value("ETag");
    EXPECT_EQ(gz_etag, etag.substr(0, etag.size() - 1) + "-gzip\"") << path;
    // Either tag revalidates the gzip answer; the 304 names the variant asked about.
    for (const auto& tag : {etag, gz_etag}) {
      auto r = Get(path, {{"Accept-Encoding", "gzip"}, {"If-None-Match", tag}});
      EXPECT_EQ(r->status, 304) << path << " " << tag;
    }
    EXPECT_EQ(Get(path, {{"If-None-Match", gz_etag}})->status, 304) << path;
  }
}

TEST_F(ContractRules, TableAnswersCarryAnEtagAndVaryOnAccept) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});
  const std::string path = "/v1/jobs/" + id + "/result?table=%2Ffits";
  auto as_json = Get(path);
  ASSERT_EQ(as_json->status, 200) << as_json->body;
  auto as_csv = Get(path, {{"Accept", "text/csv"}});
  ASSERT_EQ(as_csv->status, 200) << as_csv->body;
  EXPECT_EQ(as_csv->get_header_value("Content-Type"), "text/csv; charset=utf-8");
  for (const auto* r : {&as_json, &as_csv}) {
    EXPECT_NE((*r)->get_header_value("Vary").find("Accept"), std::string::npos);
    EXPECT_FALSE((*r)->get_header_value("ETag").empty());
  }
  EXPECT_NE(as_json->get_header_value("ETag"), as_csv->get_header_value("ETag"));
  auto again =
      Get(path, {{"Accept", "text/csv"}, {"If-None-Match", as_csv->get_header_value("ETag")}});
  EXPECT_EQ(again->status, 304);
}

TEST_F(ContractRules, ListsLinkTheirNextPage) {
  SubmitFit();
  Post(c, "/v1/jobs", {{"kind", "poly_fit"}, {"spec", kSmallFit["spec"]}, {"name", "second"}});
  auto first = Get("/v1/jobs?limit=1&view=summary");
  const json page = Body(first);
  ASSERT_TRUE(page["next_cursor"].is_string());
  const std::string link = first->get_header_value("Link");
  const std::string target =
      "/v1/jobs?limit=1&view=summary&cursor=" + page["next_cursor"].get<std::string>();
  EXPECT_EQ(link, "<" + target + ">; rel=\"next\"");
  auto second = Get(target);
  EXPECT_EQ(Body(second)["items"].size(), 1u);
  EXPECT_TRUE(Body(second)["next_cursor"].is_null());
  EXPECT_EQ(second->get_header_value("Link"), "") << "the last page links nowhere";

  ASSERT_EQ(Post(c, "/v1/sweeps", FitSweep({1}))->status, 202);
  ASSERT_EQ(Post(c, "/v1/sweeps", FitSweep({2}))->status, 202);
  auto sweeps = Get("/v1/sweeps?limit=1");
  const json sweep_page = Body(sweeps);
  ASSERT_TRUE(sweep_page["next_cursor"].is_string()) << sweeps->body;
  EXPECT_EQ(sweeps->get_header_value("Link"),
            "</v1/sweeps?limit=1&cursor=" + sweep_page["next_cursor"].get<std::string>() +
                ">; rel=\"next\"");
}

TEST_F(ContractRules, SweepsSayWhoCreatedThem) {
  auto r = Post(c, "/v1/sweeps", FitSweep({1, 2}));
  ASSERT_EQ(r->status, 202) << r->body;
  EXPECT_EQ(Body(r)["created_by"], "local");
  EXPECT_EQ(Body(r)["project"], "default");
  const std::string id = Body(r)["id"];
  EXPECT_EQ(Body(Get("/v1/sweeps/" + id))["created_by"], "local");
  EXPECT_EQ(Body(Get("/v1/sweeps"))["items"][0]["created_by"], "local");
}

// Every body below against the schema the served document gives its 200 (no $refs in these).
TEST_F(ContractRules, PresetsMatchTheirOwnSchema) {
  const json doc = Body(Get("/openapi.json"));
  jobs::SchemaValidator presets(doc["components"]["schemas"]["Presets"]);
  engine::FieldErrors errors;
  presets.Validate(Body(Get("/v1/presets")), errors);
  for (const auto& e : errors) ADD_FAILURE() << e.path << ": " << e.message;
}

TEST_F(ContractRules, TheDocumentDeclaresTheResponseHeaders) {
  const json paths = Body(Get("/openapi.json"))["paths"];
  const auto headers = [&](const char* path, const char* method, const char* status) {
    const json& r = paths[path][method]["responses"][status];
    return r.contains("headers") ? r["headers"] : json::object();
  };
  EXPECT_TRUE(headers("/v1/jobs/{id}", "get", "200").contains("ETag"));
  EXPECT_TRUE(headers("/v1/jobs/{id}", "get", "200").contains("Retry-After"));
  EXPECT_TRUE(headers("/v1/jobs/{id}", "get", "304").contains("ETag"));
  EXPECT_TRUE(headers("/v1/jobs", "post", "202").contains("Location"));
  EXPECT_TRUE(headers("/v1/jobs", "post", "429").contains("Retry-After"));
  EXPECT_TRUE(headers("/v1/jobs", "get", "200").contains("Link"));
  EXPECT_TRUE(headers("/v1/sweeps", "post", "202").contains("Location"));
  EXPECT_TRUE(headers("/v1/sweeps/{id}", "get", "200").contains("ETag"));
  EXPECT_TRUE(headers("/v1/jobs/{id}/result", "get", "206").contains("Content-Range"));
  EXPECT_TRUE(headers("/v1/jobs/{id}/result", "get", "416").contains("Content-Range"));
  EXPECT_TRUE(headers("/v1/jobs/{id}/result", "get", "200").contains("ETag"));
  EXPECT_TRUE(paths["/v1/jobs/{id}/result"]["get"]["responses"]["206"].contains("content"));
  // HEAD answers the same headers.
  EXPECT_TRUE(headers("/v1/jobs/{id}", "head", "200").contains("ETag"));
}

TEST_F(ContractRules, EveryCsvAnswerIsUtf8WithCrlf) {
  const std::string id = SubmitFit();
  WaitFor(c, id, {"succeeded"});
  auto sweep = Post(c, "/v1/sweeps", FitSweep({1, 2}));
  const std::string sweep_id = Body(sweep)["id"];
  testing::WaitForState(c, "/v1/sweeps/" + sweep_id, {"succeeded"}, std::chrono::seconds(30));
  const std::vector<std::pair<std::string, httplib::Headers>> answers = {
      {"/v1/jobs/" + id + "/result?table=%2Ffits", {{"Accept", "text/csv"}}},
      {"/v1/sweeps/" + sweep_id + "/table", {{"Accept", "text/csv"}}},
      {"/v1/sweeps/" + sweep_id + "/table.csv", {}}};
  for (const auto& [path, headers] : answers) {
    auto r = Get(path, headers);
    ASSERT_EQ(r->status, 200) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "text/csv; charset=utf-8") << path;
    ASSERT_GE(r->body.size(), 2u);
    EXPECT_EQ(r->body.substr(r->body.size() - 2), "\r\n") << path;
    for (size_t at = r->body.find('\n'); at != std::string::npos; at = r->body.find('\n', at + 1))
      EXPECT_EQ(r->body[at - 1], '\r') << path << " at " << at;
  }
}

}  // namespace
}  // namespace cablessail
