#include "api/compression.hpp"

#include <httplib.h>

#include <sstream>

#include "api/conditional.hpp"

namespace cablessail::api {

void LimitCompression(const httplib::Request& req, const httplib::Response& res) {
  auto& headers = const_cast<httplib::Request&>(req).headers;
  const auto it = headers.find("Accept-Encoding");
  if (it == headers.end()) return;
  if (res.body.size() > kMaxCompressedBodyBytes) {
    headers.erase(it);
    return;
  }
  // Rebuild the list without br (httplib matches the substring "br" anywhere in the value).
  std::stringstream list(it->second);
  std::string kept;
  for (std::string coding; std::getline(list, coding, ',');) {
    if (coding.find("br") != std::string::npos) continue;
    if (!kept.empty()) kept.push_back(',');
    kept.append(coding);
  }
  it->second = kept;
}

void MarkEncodedRepresentation(const httplib::Request& req, httplib::Response& res) {
  const std::string etag = res.get_header_value("ETag");
  bool gzip = false;
  if (res.status == 304) {
    if (etag.empty()) return;
    const std::string asked = req.get_header_value("If-None-Match");
    std::string variant = GzipETag(etag);
    if (variant.rfind("W/", 0) == 0) variant.erase(0, 2);  // either form may be asked about
    gzip = asked.find(variant) != std::string::npos;
  } else {
    // Whether httplib would gzip this type for a client that asks (it declares no other test).
    static const auto& probe = *new const httplib::Request([] {
      httplib::Request r;
      r.headers.emplace("Accept-Encoding", "gzip");
      return r;
    }());
    using httplib::detail::EncodingType;
    if (httplib::detail::encoding_type(probe, res) == EncodingType::None) return;
    gzip = !res.body.empty() && httplib::detail::encoding_type(req, res) == EncodingType::Gzip;
  }
  const std::string vary = res.get_header_value("Vary");
  res.headers.erase("Vary");  // set_header adds a second field; these replace the first
  res.set_header("Vary", vary.empty() ? "Accept-Encoding" : vary + ", Accept-Encoding");
  if (gzip && !etag.empty()) {
    res.headers.erase("ETag");
    res.set_header("ETag", GzipETag(etag));
  }
}

}  // namespace cablessail::api
