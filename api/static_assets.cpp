#include "api/static_assets.hpp"

#include <httplib.h>

#include <fstream>
#include <sstream>
#include <system_error>

#include "api/conditional.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/core/problem.hpp"

namespace cablessail::api {
namespace fs = std::filesystem;

namespace {

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// Replaces the server-wide defaults (set_default_headers puts a `default-src 'none'` policy on
// every response; two policies would both apply and block the page's own scripts).
void SetSecurityHeaders(httplib::Response& res) {
  for (const char* name : {"Content-Security-Policy", "X-Content-Type-Options", "Referrer-Policy"})
    res.headers.erase(name);
  res.set_header("Content-Security-Policy", kDashboardCsp);
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
}

}  // namespace

StaticAssets::StaticAssets(const fs::path& root) : root_(root.string()) {
  std::error_code ec;
  if (root.empty() || !fs::is_directory(root, ec)) return;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return;
  for (auto it = fs::recursive_directory_iterator(base, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    const std::string rel = fs::relative(it->path(), base, ec).generic_string();
    if (ec || rel.empty() || rel.rfind("..", 0) == 0) continue;
    File f;
    f.body = ReadFile(it->path());
    f.content_type = ContentType(rel);
    // Built by appending: GCC 12 warns falsely (-Wrestrict) on `"\"" + hex` inlined here.
    f.etag.push_back('"');
    f.etag += jobs::Sha256Hex(f.body);
    f.etag.push_back('"');
    f.immutable = rel.rfind("assets/", 0) == 0;
    std::string url(1, '/');
    url += rel;
    files_.emplace(std::move(url), std::move(f));
  }
}

std::string StaticAssets::ContentType(const std::string& path) {
  static const auto& kTypes = *new const std::map<std::string, std::string>{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".map", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".woff2", "font/woff2"},
  };
  const auto dot = path.rfind('.');
  const auto slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    return "application/octet-stream";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

bool StaticAssets::NoneMatch(const std::string& header, const std::string& etag) {
  return ETagListMatches(header, etag);
}

bool StaticAssets::Serve(const httplib::Request& req, httplib::Response& res) const {
  if (req.method != "GET" && req.method != "HEAD") return false;
  const std::string path = req.path == "/" ? "/index.html" : req.path;
  const auto it = files_.find(path);
  if (it == files_.end()) {
    if (path != "/index.html") return false;
    // `/` before the front end was built: say how, rather than a bare 404.
    res.status = 404;
    res.set_content(
        jobs::MakeProblem(jobs::Code::kNotFound, "the dashboard is not built in '" + root_ +
                                                     "': run `npm ci && npm run build` in web/ (or "
                                                     "scripts/serve.sh), or pass --web-root DIR")
            .ToJson()
            .dump(),
        "application/problem+json");
    return true;
  }
  const File& f = it->second;
  SetSecurityHeaders(res);
  res.set_header("ETag", f.etag);
  // Hash-named files never change under their name; index.html names the current ones, so it
  // is revalidated on every load (a 304 when nothing changed).
  res.set_header("Cache-Control", f.immutable ? "public, max-age=31536000, immutable" : "no-cache");
  if (NoneMatch(req.get_header_value("If-None-Match"), f.etag)) {
    res.status = 304;
    return true;
  }
  res.status = 200;
  res.set_content(f.body, f.content_type);
  return true;
}

std::string DefaultWebRoot(const std::string& executable_path) {
  std::error_code ec;
  const fs::path exe = fs::weakly_canonical(fs::path(executable_path), ec);
  if (!ec && !exe.empty()) {
    const fs::path beside = exe.parent_path().parent_path() / "web" / "dist";
    if (fs::is_regular_file(beside / "index.html", ec)) return beside.string();
  }
#ifdef CABLESSAIL_WEB_ROOT
  return CABLESSAIL_WEB_ROOT;
#else
  return "web/dist";
#endif
}

}  // namespace cablessail::api
