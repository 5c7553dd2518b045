#include "jobs/core/request.hpp"

#include <algorithm>
#include <cstring>

#include "jobs/core/canonical.hpp"
#include "jobs/core/work_budget.hpp"

namespace cablessail::jobs {

const JobKind* FindKindField(const json& body, const KindRegistry& kinds,
                             engine::FieldErrors& errors) {
  const JobKind* kind = nullptr;
  if (!body.contains("kind")) {
    errors.push_back({"/kind", "is required"});
  } else if (!body["kind"].is_string()) {
    errors.push_back({"/kind", "must be a string"});
  } else if ((kind = kinds.Find(body["kind"].get<std::string>())) == nullptr) {
    std::string known;
    for (const auto* k : kinds.All()) known += (known.empty() ? "" : ", ") + k->name();
    errors.push_back({"/kind", "must be one of the registered kinds (" + known + ")"});
  }
  return kind;
}

void ParseNameAndTags(const json& body, std::optional<std::string>& name,
                      std::vector<std::string>& tags, engine::FieldErrors& errors) {
  if (body.contains("name")) {
    const auto has_control = [](const std::string& t) {
      return std::any_of(t.begin(), t.end(),
                         [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
    };
    if (!body["name"].is_string() || body["name"].get<std::string>().empty() ||
        body["name"].get<std::string>().size() > 200 ||
        has_control(body["name"].get<std::string>())) {
      errors.push_back(
          {"/name", "must be a string of 1 to 200 characters without control characters"});
    } else {
      name = body["name"].get<std::string>();
    }
  }
  if (body.contains("tags")) {
    const auto valid_tag = [](const std::string& t) {
      return !t.empty() && t.size() <= 64 && std::all_of(t.begin(), t.end(), [](char c) {
        // (strchr finds the terminator too: a NUL must not pass as an allowed character)
        return std::isalnum(static_cast<unsigned char>(c)) ||
               (c != '\0' && std::strchr("_.:=-", c) != nullptr);
      });
    };
    if (!body["tags"].is_array() || body["tags"].size() > 32) {
      errors.push_back({"/tags", "must be an array of at most 32 tags"});
    } else {
      for (size_t i = 0; i < body["tags"].size(); ++i) {
        const auto& tag = body["tags"][i];
        if (!tag.is_string() || !valid_tag(tag.get<std::string>())) {
          errors.push_back({"/tags/" + std::to_string(i),
                            "must be 1 to 64 characters of letters, digits and _ . : = -"});
        } else {
          tags.push_back(tag.get<std::string>());
        }
      }
    }
  }
}

std::variant<JobRequest, Problem> ParseJobRequest(const json& body, const KindRegistry& kinds,
                                                  const WorkLimits& limits) {
  engine::FieldErrors errors;
  if (!body.is_object()) {
    return MakeProblem(Code::kUnprocessable, "the request body must be a JSON object",
                       {{"", "must be an object"}});
  }
  for (auto it = body.begin(); it != body.end(); ++it) {
    if (it.key() != "kind" && it.key() != "spec" && it.key() != "name" && it.key() != "tags") {
      errors.push_back({JsonPointerAppend("", it.key()), "is not a known field"});
    }
  }
  const JobKind* kind = FindKindField(body, kinds, errors);
  if (!body.contains("spec")) {
    errors.push_back({"/spec", "is required"});
  } else if (!body["spec"].is_object()) {
    errors.push_back({"/spec", "must be an object"});
  }
  JobRequest request;
  ParseNameAndTags(body, request.name, request.tags, errors);
  if (errors.empty() && kind != nullptr) {
    engine::FieldErrors spec_errors;
    auto normalized = kind->Normalize(CanonicalValue(body["spec"]), spec_errors);
    if (normalized) spec_errors = CheckWorkBudget(kind->name(), *normalized, limits);
    engine::AppendErrors(errors, "/spec", spec_errors);
    if (normalized) request.spec = std::move(*normalized);
  }
  if (!errors.empty()) {
    const std::string detail =
        std::to_string(errors.size()) + " field(s) failed validation; see errors";
    Problem p = MakeProblem(Code::kUnprocessable, detail, std::move(errors));
    p.reason = "invalid_spec";
    return p;
  }
  request.kind = kind;
  request.spec_hash = SpecHash(kind->name(), request.spec);
  request.request_hash = Sha256Hex(CanonicalJson(body));
  return request;
}

}  // namespace cablessail::jobs
