#include "api/compression.hpp"

#include <httplib.h>

#include <sstream>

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

}  // namespace cablessail::api
