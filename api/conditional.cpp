#include "api/conditional.hpp"

#include <httplib.h>

#include <algorithm>

namespace cablessail::api {
namespace {

constexpr std::string_view kGzipSuffix = "-gzip\"";

// "W/\"x-gzip\"" → "\"x\"": the opaque tag a weak comparison looks at.
std::string Opaque(std::string tag) {
  if (tag.rfind("W/", 0) == 0) tag.erase(0, 2);
  if (tag.size() > kGzipSuffix.size() &&
      tag.compare(tag.size() - kGzipSuffix.size(), kGzipSuffix.size(), kGzipSuffix) == 0) {
    tag.replace(tag.size() - kGzipSuffix.size(), kGzipSuffix.size(), "\"");
  }
  return tag;
}

}  // namespace

std::string TrimHeaderValue(const std::string& value) {
  const size_t begin = value.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  return value.substr(begin, value.find_last_not_of(" \t") - begin + 1);
}

std::string QuotedETag(const std::string& opaque) {
  // Appended, not "\"" + ...: GCC 12 warns falsely (-Wrestrict) on that inlined insert.
  std::string tag(1, '"');
  tag += opaque;
  tag += '"';
  return tag;
}

std::string GzipETag(const std::string& etag) {
  if (etag.size() < 2 || etag.back() != '"') return etag;
  return etag.substr(0, etag.size() - 1) + std::string(kGzipSuffix);
}

bool ETagListMatches(const std::string& header, const std::string& etag) {
  const std::string want = Opaque(etag);
  for (size_t start = 0; start < header.size();) {
    const size_t comma = std::min(header.find(',', start), header.size());
    const std::string tag = TrimHeaderValue(header.substr(start, comma - start));
    start = comma + 1;
    if (tag == "*" || (!tag.empty() && Opaque(tag) == want)) return true;
  }
  return false;
}

std::optional<std::vector<std::string>> ParseETagList(const std::string& header) {
  std::vector<std::string> tags;
  for (size_t start = 0; start <= header.size();) {
    const size_t comma = std::min(header.find(',', start), header.size());
    const std::string tag = TrimHeaderValue(header.substr(start, comma - start));
    start = comma + 1;
    if (tag.empty()) continue;  // RFC 9110 §5.6.1: empty list elements are ignored
    const size_t open = tag.rfind("W/", 0) == 0 ? 2 : 0;
    const bool quoted = tag.size() >= open + 2 && tag[open] == '"' && tag.back() == '"';
    // etagc: %x21 / %x23-7E / obs-text, so no quote, space or control inside.
    const bool clean =
        quoted && std::all_of(tag.begin() + static_cast<long>(open) + 1, tag.end() - 1, [](char c) {
          const auto u = static_cast<unsigned char>(c);
          return u == 0x21 || (u >= 0x23 && u != 0x7f);
        });
    if (tag != "*" && !clean) return std::nullopt;
    tags.push_back(tag);
  }
  const bool star = std::find(tags.begin(), tags.end(), "*") != tags.end();
  if (tags.empty() || (star && tags.size() > 1)) return std::nullopt;
  return tags;
}

bool IfNoneMatchHits(const httplib::Request& req, const std::string& etag) {
  return req.has_header("If-None-Match") &&
         ETagListMatches(req.get_header_value("If-None-Match"), etag);
}

}  // namespace cablessail::api
