// What a request's bytes must be before anything acts on them: clean text in the path, query and
// headers; a JSON media type; an Idempotency-Key of the allowed characters. And the query as sent.
#pragma once

#include <string>
#include <vector>

#include "api/list_query.hpp"

namespace httplib {
struct Request;
}  // namespace httplib

namespace cablessail::api {

// Strict UTF-8 (no overlongs, surrogates or code points past U+10FFFF) without control
// characters: what a path, a query or a header value may carry here.
bool IsCleanText(const std::string& s);
// The request's first field that is not clean text, as a JSON pointer ("" when all are clean).
std::string FirstUncleanField(const httplib::Request& req);

// application/json or application/<anything>+json, parameters and case ignored.
bool IsJsonMediaType(const std::string& content_type);

// Keys are opaque tokens (UUIDs, base64). httplib percent-decodes header values before we see
// them, so "%" is not allowed: the proxy in deploy/ rejects a raw "%" before it gets here.
bool IsIdempotencyKey(const std::string& key);

// Anything but GET, HEAD and OPTIONS.
bool ChangesState(const std::string& method);

// The query as sent: httplib keeps only the text up to a value's second '=', which would cut
// `where=/spec/name=x`; here a value is everything after the first '='.
QueryParams RawQuery(const httplib::Request& req);

// DNS rebinding: a web page whose name resolves to 127.0.0.1 reaches the server with its own
// name in Host, so only the names the server is meant to be reached by are answered.
// The Host values answered: `configured` as given; else, with auth off, localhost, 127.0.0.1,
// [::1] and `bind_host` with `port`; else (auth required, nothing configured) none: any Host.
std::vector<std::string> AllowedHosts(const std::vector<std::string>& configured, bool auth_required,
                                      const std::string& bind_host, int port);
// `host` (a Host header: name, name:port, [v6] or [v6]:port) against `allowed` (empty: any).
// Names compare case-insensitively; an entry without a port matches its name on any port.
bool IsAllowedHost(const std::vector<std::string>& allowed, const std::string& host);

// %g: a limit as a message shows it.
std::string FormatNumber(double v);

}  // namespace cablessail::api
