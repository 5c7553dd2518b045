#include "api/request_checks.hpp"

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <utility>
#include <vector>

namespace cablessail::api {

bool IsCleanText(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++i;
      continue;
    }
    const size_t extra = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : 1;
    if (c < 0xc2 || c > 0xf4 || i + extra >= s.size()) return false;
    std::uint32_t cp = c & (0x3fu >> extra);
    for (size_t k = 1; k <= extra; ++k) {
      const auto next = static_cast<unsigned char>(s[i + k]);
      if ((next & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (next & 0x3fu);
    }
    if ((extra == 2 && cp < 0x800) || (extra == 3 && (cp < 0x10000 || cp > 0x10ffff)) ||
        (cp >= 0xd800 && cp <= 0xdfff)) {
      return false;
    }
    i += extra + 1;
  }
  return true;
}

std::string FirstUncleanField(const httplib::Request& req) {
  if (!IsCleanText(req.path)) return "/path";
  for (const auto& [name, value] : req.params) {
    if (!IsCleanText(name) || !IsCleanText(value)) return "/query";
  }
  for (const auto& [name, value] : req.headers) {
    if (!IsCleanText(name)) return "/headers";
    // Header values may carry tabs (RFC 9110 field-content); other controls and bad UTF-8 not.
    std::string v = value;
    std::replace(v.begin(), v.end(), '\t', ' ');
    if (!IsCleanText(v)) return "/headers/" + name;
  }
  return "";
}

bool IsJsonMediaType(const std::string& content_type) {
  const std::string type = content_type.substr(0, content_type.find(';'));
  std::string lower;
  for (char c : type) {
    if (!std::isspace(static_cast<unsigned char>(c)))
      lower.push_back(static_cast<char>(std::tolower(c)));
  }
  return lower == "application/json" || (lower.rfind("application/", 0) == 0 && lower.size() > 5 &&
                                         lower.compare(lower.size() - 5, 5, "+json") == 0);
}

bool IsIdempotencyKey(const std::string& key) {
  return !key.empty() && key.size() <= 200 && std::all_of(key.begin(), key.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("._:~+/=-", c) != nullptr;
  });
}

bool ChangesState(const std::string& method) {
  return method != "GET" && method != "HEAD" && method != "OPTIONS";
}

QueryParams RawQuery(const httplib::Request& req) {
  QueryParams out;
  const auto q = req.target.find('?');
  if (q == std::string::npos) return out;
  const std::string query = req.target.substr(q + 1);
  for (size_t start = 0; start < query.size();) {
    const size_t amp = std::min(query.find('&', start), query.size());
    const std::string item = query.substr(start, amp - start);
    start = amp + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    out.emplace(
        httplib::detail::decode_url(item.substr(0, eq), true),
        eq == std::string::npos ? "" : httplib::detail::decode_url(item.substr(eq + 1), true));
  }
  return out;
}

namespace {

// "name:port" → {name, port}; "[v6]:port" → {"[v6]", port}; no port → {name, ""}. Lowercased.
std::pair<std::string, std::string> SplitHost(std::string host) {
  std::transform(host.begin(), host.end(), host.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (host.empty()) return {host, ""};
  const size_t name_end = host.rfind(host[0] == '[' ? ']' : ':');
  if (name_end == std::string::npos) return {host, ""};
  if (host[0] != '[') return {host.substr(0, name_end), host.substr(name_end + 1)};
  if (name_end + 1 < host.size() && host[name_end + 1] == ':') {
    return {host.substr(0, name_end + 1), host.substr(name_end + 2)};
  }
  return {host.substr(0, name_end + 1), ""};
}

}  // namespace

std::vector<std::string> AllowedHosts(const std::vector<std::string>& configured,
                                      bool auth_required, const std::string& bind_host, int port) {
  if (!configured.empty() || auth_required) return configured;
  const std::string at = std::string(":").append(std::to_string(port));
  std::vector<std::string> out;
  for (const char* name : {"localhost", "127.0.0.1", "[::1]"}) out.push_back(name + at);
  std::string bind = bind_host;
  if (bind.find(':') != std::string::npos && bind[0] != '[') {
    bind.insert(0, 1, '[').push_back(']');  // an IPv6 literal as Host writes it
  }
  bind.append(at);
  if (!bind_host.empty() && std::find(out.begin(), out.end(), bind) == out.end()) {
    out.push_back(bind);
  }
  return out;
}

bool IsAllowedHost(const std::vector<std::string>& allowed, const std::string& host) {
  if (allowed.empty()) return true;
  if (host.empty()) return false;
  const auto asked = SplitHost(host);
  return std::any_of(allowed.begin(), allowed.end(), [&asked](const std::string& entry) {
    const auto allowed_entry = SplitHost(entry);
    return allowed_entry.first == asked.first &&
           (allowed_entry.second.empty() || allowed_entry.second == asked.second);
  });
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace cablessail::api
