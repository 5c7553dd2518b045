// Conditional requests (RFC 9110 §13): one reading of If-None-Match and If-Match for every route
// (jobs, results, tables, sweeps, the dashboard's files), and the ETag of a gzip answer.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace httplib {
struct Request;
}  // namespace httplib

namespace cablessail::api {

// The value without leading and trailing spaces and tabs.
std::string TrimHeaderValue(const std::string& value);

// A strong ETag of an opaque tag: "\"" + tag + "\"".
std::string QuotedETag(const std::string& opaque);

// A representation's ETag once httplib gzips it: "abc" → "abc-gzip" (W/ kept). A gzip body is
// another representation (RFC 9110 §8.8.3), so it cannot share the identity body's strong tag.
std::string GzipETag(const std::string& etag);

// Does an If-None-Match value match `etag`? The weak comparison of §13.1.2 over a list of tags
// (W/ ignored on either side), "*" matching anything; the tag's -gzip variant counts as the
// same, since 304 carries no body to be encoded.
bool ETagListMatches(const std::string& header, const std::string& etag);

// An If-Match / If-None-Match value as its entity tags ("*" alone, or 1+ of [W/]"etagc*"
// separated by commas); nullopt when it is neither (a bare word, a stray quote, empty).
std::optional<std::vector<std::string>> ParseETagList(const std::string& header);

// The request's If-None-Match against `etag` (false without the header).
bool IfNoneMatchHits(const httplib::Request& req, const std::string& etag);

}  // namespace cablessail::api
