// The dashboard's built files (web/dist, made by `npm run build` in web/) served at `/`.
// Every file is read once at start-up: the build is small (well under 1 MB) and changes only on
// deploy, so each file's strong ETag (SHA-256 of its bytes) is computed once. Only files found
// under the root are ever answered — a request path is a key into that table, never joined to
// the root on disk — so `..`, encoded or not, cannot reach anything else.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace cablessail::api {

// The dashboard's policy: its own scripts, styles and API only. Canvas PNG export uses data:
// URLs and CSV export blob: URLs, hence img-src; uPlot styles through the CSSOM (element.style),
// which style-src 'self' allows, so nothing needs 'unsafe-inline'.
inline constexpr const char* kDashboardCsp =
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self'; font-src 'self'; object-src 'none'; base-uri 'none'; "
    "form-action 'self'; frame-ancestors 'none'";

class StaticAssets {
 public:
  // Loads every regular file under root (symlinks are not followed). A missing or empty root
  // serves a 404 problem at `/` saying how to build the dashboard.
  explicit StaticAssets(const std::filesystem::path& root);

  // Answers GET/HEAD of "/", "/index.html" and every loaded file; returns false (and leaves res
  // alone) for any other request so the API's own 404/405 apply.
  bool Serve(const httplib::Request& req, httplib::Response& res) const;

  size_t file_count() const { return files_.size(); }
  const std::string& root() const { return root_; }

  // "text/javascript; charset=utf-8" etc. by extension; application/octet-stream otherwise.
  static std::string ContentType(const std::string& path);
  // Whether an If-None-Match header value matches a strong ETag (weak comparison, RFC 9110
  // §13.1.2: a list of tags, W/ prefixes, or *).
  static bool NoneMatch(const std::string& header, const std::string& etag);

 private:
  struct File {
    std::string body, content_type, etag;
    bool immutable = false;  // hash-named (under /assets/): cache for a year
  };
  std::map<std::string, File> files_;  // by URL path, e.g. "/index.html", "/assets/index-ab12.js"
  std::string root_;
};

// The web root `serve` uses without --web-root: web/dist next to the build directory holding the
// executable (build/cablessail → web/dist), else the source tree's web/dist compiled in by CMake.
std::string DefaultWebRoot(const std::string& executable_path);

}  // namespace cablessail::api
