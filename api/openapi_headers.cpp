// The response headers the server sets, declared on the responses that carry them (ETag,
// Location, Retry-After, Content-Range, Link, Vary), and the 206's content. Rules over the built
// paths, so an operation added later with a Job or Sweep body or a 304 gets them too.
#include "api/openapi_parts.hpp"

namespace cablessail::api::openapi {
namespace {

json Header(const std::string& description, const char* type = "string") {
  return {{"description", description}, {"schema", {{"type", type}}}};
}

const json& ETagHeader() {
  static const auto& h = *new const json(Header(
      "The representation's entity tag: send it back in If-None-Match for a 304 (a list, W/ "
      "tags and * are accepted) or, for a job, in If-Match to PATCH only that version. A gzip "
      "answer's tag ends in -gzip\" (either form revalidates)"));
  return h;
}

const json& RetryAfterHeader(const std::string& when) {
  static auto& cache = *new std::map<std::string, json>;
  auto [it, added] = cache.try_emplace(when);
  if (added) it->second = Header("Seconds to wait before asking again: " + when, "integer");
  return it->second;
}

// The $ref name of a JSON response's schema, "" if none.
std::string BodySchema(const json& response) {
  if (!response.contains("content") || !response["content"].contains("application/json")) return "";
  const json& schema = response["content"]["application/json"]["schema"];
  if (!schema.contains("$ref")) return "";
  const std::string ref = schema["$ref"];
  return ref.substr(ref.rfind('/') + 1);
}

void DeclareResultHeaders(json& responses) {
  const json content_range =
      Header("bytes <first>-<last>/<size> on a 206 (one range); bytes */<size> on a 416");
  responses["206"]["headers"]["Content-Range"] = content_range;
  responses["416"]["headers"]["Content-Range"] = content_range;
  // httplib answers one range in the result's own type and several as multipart/byteranges.
  const json slice = {{"type", "string"},
                      {"description", "The asked-for bytes of the result's JSON text"}};
  responses["206"]["content"] = {{"application/json", {{"schema", slice}}},
                                 {"multipart/byteranges", {{"schema", slice}}}};
  responses["200"]["headers"]["Vary"] =
      Header("Accept (with ?table=: JSON or CSV), Accept-Encoding");
  responses["409"]["headers"]["Retry-After"] = RetryAfterHeader("1 while the job is live");
}

}  // namespace

void AddResponseHeaders(json& paths) {
  for (auto& [path, item] : paths.items()) {
    (void)path;
    for (auto& [method, op] : item.items()) {
      (void)method;
      const std::string id = op["operationId"];
      auto& responses = op["responses"];
      const bool revalidates = responses.contains("304");
      for (auto& [code, response] : responses.items()) {
        auto& headers = response["headers"];
        const std::string body = BodySchema(response);
        const bool resource =
            (code == "200" || code == "202") && (body == "Job" || body == "Sweep");
        if (resource || (revalidates && (code == "200" || code == "206" || code == "304")) ||
            code == "412") {
          headers["ETag"] = ETagHeader();
        }
        if (resource || (id == "getJob" && code == "304")) {
          headers["Retry-After"] = RetryAfterHeader(
              "1 while the " + std::string(body == "Sweep" ? "sweep's points are" : "job is") +
              " live");
        }
        if (code == "429") headers["Retry-After"] = RetryAfterHeader("when the token may submit");
        if (code == "503" || code == "507") headers["Retry-After"] = RetryAfterHeader("5");
        if ((id == "submitJob" || id == "submitSweep") && (code == "200" || code == "202")) {
          headers["Location"] = Header("The path of the " + body + " (/v1/" +
                                       (body == "Sweep" ? "sweeps" : "jobs") + "/{id})");
        }
        if ((id == "listJobs" || id == "listSweeps") && code == "200") {
          headers["Link"] = Header(
              "<the same query with ?cursor=next_cursor>; rel=\"next\" (RFC 8288), while "
              "next_cursor is not null");
        }
        if (headers.empty()) response.erase("headers");
      }
      if (id == "getJobResult") DeclareResultHeaders(responses);
    }
  }
}

}  // namespace cablessail::api::openapi
