// The dashboard's static files served by `cablessail serve --web-root DIR`: content types, strong
// ETags and 304s, caching by kind of file, the Content-Security-Policy, and that nothing outside
// the web root (.., encoded .., symlinks) is ever answered. Against a real server over HTTP.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "api/compression.hpp"
#include "api/static_assets.hpp"
#include "jobs/core/canonical.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace cablessail {
namespace {

namespace fs = std::filesystem;
using api::StaticAssets;
using testing::ServerProcess;

const std::string kIndex =
    "<!doctype html><script type=\"module\" src=\"/assets/index-Ab12.js\"></script>";
const std::string kScript = "console.log('dashboard');";
const std::string kSecret = "top secret outside the web root";

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

TEST(StaticAssetsUnit, ContentTypesByExtension) {
  EXPECT_EQ(StaticAssets::ContentType("/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(StaticAssets::ContentType("/assets/index-Ab12.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(StaticAssets::ContentType("/assets/index-Ab12.CSS"), "text/css; charset=utf-8");
  EXPECT_EQ(StaticAssets::ContentType("/favicon.svg"), "image/svg+xml");
  EXPECT_EQ(StaticAssets::ContentType("/assets/x.png"), "image/png");
  EXPECT_EQ(StaticAssets::ContentType("/LICENSE"), "application/octet-stream");
  EXPECT_EQ(StaticAssets::ContentType("/a.b/README"), "application/octet-stream");
}

TEST(StaticAssetsUnit, IfNoneMatchListsWeakAndStar) {
  const std::string tag = "\"abc\"";
  EXPECT_TRUE(StaticAssets::NoneMatch("\"abc\"", tag));
  EXPECT_TRUE(StaticAssets::NoneMatch("\"x\", W/\"abc\"", tag));
  EXPECT_TRUE(StaticAssets::NoneMatch("*", tag));
  EXPECT_FALSE(StaticAssets::NoneMatch("", tag));
  EXPECT_FALSE(StaticAssets::NoneMatch("\"abcd\"", tag));
  EXPECT_FALSE(StaticAssets::NoneMatch("abc", tag));
}

TEST(StaticAssetsUnit, DefaultWebRootIsWebDistBesideTheBuildDirectory) {
  cablessail::testing::TempDir dir;
  const fs::path repo = dir.File("repo");
  Write(repo / "build-serve" / "cablessail", "");
  EXPECT_EQ(api::DefaultWebRoot((repo / "build-serve" / "cablessail").string()),
            std::string(CABLESSAIL_SOURCE_DIR) + "/web/dist")
      << "nothing built beside it: the compiled-in source tree's web/dist";
  Write(repo / "web" / "dist" / "index.html", kIndex);
  EXPECT_EQ(api::DefaultWebRoot((repo / "build-serve" / "cablessail").string()),
            (repo / "web" / "dist").string());
}

class StaticAssetsHttp : public ::testing::Test {
 protected:
  cablessail::testing::TempDir dir;
  fs::path root = dir.File("web");
  void SetUp() override {
    Write(root / "index.html", kIndex);
    Write(root / "favicon.svg", "<svg xmlns=\"http://www.w3.org/2000/svg\"/>");
    Write(root / "assets" / "index-Ab12.js", kScript);
    Write(root / "assets" / "index-Cd34.css", "body{color:#111}");
    Write(dir.File("secret.txt"), kSecret);
    fs::create_symlink(dir.File("secret.txt"), root / "assets" / "leak.txt");
  }
  std::unique_ptr<ServerProcess> Start() {
    return std::make_unique<ServerProcess>(dir.File("db.sqlite"),
                                           std::vector<std::string>{"--web-root", root.string()});
  }
};

TEST_F(StaticAssetsHttp, IndexAndAssetsWithTypesCachingAndCsp) {
  auto server = Start();
  auto c = server->Client();
  auto index = c.Get("/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_EQ(index->body, kIndex);
  EXPECT_EQ(index->get_header_value("Content-Type"), "text/html; charset=utf-8");
  EXPECT_EQ(index->get_header_value("Cache-Control"), "no-cache");
  std::string etag = "\"";  // built in steps: GCC 12 warns falsely (-Wrestrict) on "\"" + s
  etag.append(jobs::Sha256Hex(kIndex)).push_back('"');
  EXPECT_EQ(index->get_header_value("ETag"), etag);
  // Exactly one policy: a second (e.g. the API's default-src 'none') would apply as well.
  EXPECT_EQ(index->get_header_value_count("Content-Security-Policy"), 1u);
  const std::string csp = index->get_header_value("Content-Security-Policy");
  EXPECT_NE(csp.find("default-src 'self'"), std::string::npos) << csp;
  EXPECT_NE(csp.find("script-src 'self'"), std::string::npos) << csp;
  EXPECT_EQ(csp.find("unsafe-inline"), std::string::npos) << csp;
  EXPECT_EQ(csp.find("unsafe-eval"), std::string::npos) << csp;
  EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << csp;
  EXPECT_EQ(index->get_header_value("X-Content-Type-Options"), "nosniff");
  EXPECT_EQ(c.Get("/index.html")->body, kIndex);

  auto js = c.Get("/assets/index-Ab12.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->body, kScript);
  EXPECT_EQ(js->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(js->get_header_value("Cache-Control"), "public, max-age=31536000, immutable");
  EXPECT_EQ(js->get_header_value_count("Content-Security-Policy"), 1u);
  EXPECT_EQ(js->get_header_value_count("X-Content-Type-Options"), 1u);
  EXPECT_EQ(c.Get("/assets/index-Cd34.css")->get_header_value("Content-Type"),
            "text/css; charset=utf-8");
  auto svg = c.Get("/favicon.svg");
  EXPECT_EQ(svg->get_header_value("Content-Type"), "image/svg+xml");
  EXPECT_EQ(svg->get_header_value("Cache-Control"), "no-cache");

  auto head = c.Head("/assets/index-Ab12.js");
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_TRUE(head->body.empty());
  EXPECT_EQ(head->get_header_value("ETag"), js->get_header_value("ETag"));

  // The API is unchanged beside it.
  EXPECT_EQ(c.Get("/healthz")->status, 200);
  EXPECT_EQ(c.Get("/v1/nothing")->status, 404);
}

TEST_F(StaticAssetsHttp, IfNoneMatchGives304WithTheSameEtag) {
  auto server = Start();
  auto c = server->Client();
  for (const char* path : {"/", "/assets/index-Ab12.js"}) {
    auto first = c.Get(path);
    ASSERT_TRUE(first);
    const std::string etag = first->get_header_value("ETag");
    ASSERT_FALSE(etag.empty());
    auto again = c.Get(path, {{"If-None-Match", etag}});
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304) << path;
    EXPECT_TRUE(again->body.empty());
    EXPECT_EQ(again->get_header_value("ETag"), etag);
    EXPECT_FALSE(again->get_header_value("Cache-Control").empty());
    auto other = c.Get(path, {{"If-None-Match", "\"0000\""}});
    EXPECT_EQ(other->status, 200) << path;
  }
}

TEST_F(StaticAssetsHttp, NothingOutsideTheRootIsServed) {
  auto server = Start();
  auto c = server->Client();
  for (const char* path :
       {"/../secret.txt", "/assets/../../secret.txt", "/%2e%2e/secret.txt",
        "/assets/%2e%2e/%2e%2e/secret.txt", "/assets/..%2f..%2fsecret.txt", "/assets/leak.txt",
        "/assets//../../secret.txt", "/..%5csecret.txt", "/etc/passwd", "/assets/"}) {
    auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->body.find(kSecret), std::string::npos) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json") << path;
  }
  // Only GET and HEAD: a POST to a file is no route.
  auto post = c.Post("/index.html", "{}", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 404);
}

// Browsers send "gzip, deflate, br": gzip, never httplib's slow quality-11 brotli, and nothing
// for bodies too large to be worth compressing (api/compression.hpp).
TEST_F(StaticAssetsHttp, BrowsersGetGzipAndLargeBodiesGoUncompressed) {
  Write(root / "assets" / "big-Ef56.js", std::string(api::kMaxCompressedBodyBytes + 1, 'a'));
  Write(root / "assets" / "mid-Gh78.js", std::string(100000, 'b'));
  auto server = Start();
  auto c = server->Client();
  const httplib::Headers browser = {{"Accept-Encoding", "gzip, deflate, br, zstd"}};
  auto mid = c.Get("/assets/mid-Gh78.js", browser);
  ASSERT_TRUE(mid);
  EXPECT_EQ(mid->get_header_value("Content-Encoding"), "gzip");
  EXPECT_EQ(mid->body, std::string(100000, 'b'));
  auto api = c.Get("/v1/kinds/boom_statics", browser);
  ASSERT_TRUE(api);
  EXPECT_EQ(api->get_header_value("Content-Encoding"), "gzip");
  auto br_only = c.Get("/assets/mid-Gh78.js", {{"Accept-Encoding", "br"}});
  EXPECT_EQ(br_only->get_header_value("Content-Encoding"), "");
  auto big = c.Get("/assets/big-Ef56.js", browser);
  ASSERT_TRUE(big);
  EXPECT_EQ(big->get_header_value("Content-Encoding"), "");
  EXPECT_EQ(big->body.size(), api::kMaxCompressedBodyBytes + 1);
}

TEST_F(StaticAssetsHttp, AnUnbuiltDashboardSaysHowToBuildIt) {
  ServerProcess server(dir.File("db.sqlite"), {"--web-root", dir.File("no-such-dir")});
  auto c = server.Client();
  auto r = c.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 404);
  EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_NE(r->body.find("npm run build"), std::string::npos) << r->body;
  EXPECT_EQ(c.Get("/healthz")->status, 200);
}

}  // namespace
}  // namespace cablessail
