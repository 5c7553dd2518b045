// Keeps httplib's on-the-fly response compression cheap. httplib 0.11 (Debian's, built with
// zlib and brotli) compresses every text/JSON response as it writes it, choosing brotli at
// quality 11 whenever Accept-Encoding names br — which every browser sends. Measured on loopback:
// the dashboard's 87 KB script took 470 ms (gzip: 8 ms), a 47 KB job list 137 ms, and a 27 MB
// motor_run result (10^5 samples) over 60 s (gzip: 3.6 s, none: 0.75 s).
#pragma once

#include <cstddef>

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace cablessail::api {

// Above this a body goes uncompressed: gzip runs at ~7 MB/s, so it only pays on links slower than
// about 60 Mbit/s, and the dashboard reads these results over loopback or a LAN.
inline constexpr size_t kMaxCompressedBodyBytes = 4u << 20;

// Call after the handler has filled res and before httplib writes it: removes br from the
// request's Accept-Encoding (gzip stays), and every encoding for bodies over the limit. httplib
// reads Accept-Encoding from the request when it writes, and offers no per-response switch; the
// request is a non-const object of httplib's, handed to handlers as const.
void LimitCompression(const httplib::Request& req, const httplib::Response& res);

// Call after LimitCompression: an answer httplib could gzip varies on Accept-Encoding (Vary,
// added to any Vary already set), and one it will gzip carries GzipETag of its ETag. A 304
// names the variant its If-None-Match named.
void MarkEncodedRepresentation(const httplib::Request& req, httplib::Response& res);

}  // namespace cablessail::api
