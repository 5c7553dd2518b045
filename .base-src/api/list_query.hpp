// GET /v1/jobs query parameters → a store ListFilter. Every parameter is checked here and a bad
// one is a 422 naming it (/query/<name>); values only ever reach SQL as bound parameters.
#pragma once

#include <map>
#include <string>

#include "jobs/core/kind.hpp"
#include "jobs/store/store.hpp"

namespace cablessail::api {

using QueryParams = std::multimap<std::string, std::string>;

// Fills `filter` (not its scope) and returns the field errors; `summary` is set for view=summary.
engine::FieldErrors ParseListQuery(const QueryParams& params, const jobs::KindRegistry& kinds,
                                   jobs::ListFilter& filter, bool& summary);

// "/spec/a/0/b" → "$.\"a\"[0].\"b\"" with the document ("spec" or "result"); errors name `where`.
std::optional<std::string> PointerToJsonPath(const std::string& pointer, std::string& document,
                                             std::string& error);

// A keyset cursor ("s<seq>", base64url) as the sweep listing issues; nullopt if not one.
std::optional<std::int64_t> DecodeSeqCursor(const std::string& cursor);

// The opaque cursor of the next page: keyset ("s<seq>") for the default order, else an offset.
std::string NextCursor(const jobs::ListFilter& filter, const jobs::JobRecord& last_on_page,
                       int page_limit);

}  // namespace cablessail::api
