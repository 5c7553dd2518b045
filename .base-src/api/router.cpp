#include "api/router.hpp"

#include <cctype>
#include <set>

namespace cablessail::api {
namespace {

std::vector<std::string> Split(const std::string& path) {
  std::vector<std::string> out;
  size_t start = 1;
  while (start <= path.size()) {
    const size_t slash = path.find('/', start);
    const size_t end = slash == std::string::npos ? path.size() : slash;
    out.push_back(path.substr(start, end - start));
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return out;
}

bool IsParamValue(const std::string& segment) {
  if (segment.empty() || segment.size() > 64) return false;
  for (char c : segment) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') return false;
  }
  return true;
}

bool Matches(const Route& route, const std::vector<std::string>& segments,
             std::vector<std::string>& params) {
  if (segments.size() != route.segments.size()) return false;
  params.clear();
  for (size_t i = 0; i < segments.size(); ++i) {
    const auto& want = route.segments[i];
    if (!want.empty() && want.front() == '{') {
      if (!IsParamValue(segments[i])) return false;
      params.push_back(segments[i]);
    } else if (want != segments[i]) {
      return false;
    }
  }
  return true;
}

}  // namespace

void Router::Add(std::string method, std::string path_template, Access access, Handler handler,
                 unsigned flags) {
  auto segments = Split(path_template);
  routes_.push_back(
      {std::move(method), std::move(path_template), std::move(segments), access, flags, handler});
}

Router::Match Router::Find(const std::string& method, const std::string& path) const {
  Match match;
  if (path.empty() || path[0] != '/') return match;
  std::set<std::string> allowed;
  const auto segments = Split(path);
  for (const auto& route : routes_) {
    if (!Matches(route, segments, match.params)) continue;
    if (route.method == method || (method == "HEAD" && route.method == "GET")) {
      match.route = &route;
      return match;
    }
    allowed.insert(route.method);
    if (route.method == "GET") allowed.insert("HEAD");
  }
  match.params.clear();
  for (const auto& m : allowed) match.allow += (match.allow.empty() ? "" : ", ") + m;
  return match;
}

}  // namespace cablessail::api
