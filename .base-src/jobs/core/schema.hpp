// A validator for the JSON Schema (2020-12) subset our schemas/ use: type, enum, const,
// properties, required, additionalProperties, items, prefixItems, min/maxItems, minimum, maximum,
// exclusiveMinimum/Maximum, min/maxLength, pattern, minProperties, propertyNames, oneOf, anyOf,
// allOf, $ref to "#/$defs/...". Every number must also be finite (NaN/inf never enter a job).
// Unknown keywords are annotations and ignored. Errors carry a JSON pointer and the rule broken.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "engine/common/status.hpp"

namespace cablessail::jobs {

class SchemaValidator {
 public:
  explicit SchemaValidator(nlohmann::json schema);
  ~SchemaValidator();
  // Appends the violations of `instance` to `errors`, paths prefixed with `base_path`.
  void Validate(const nlohmann::json& instance, engine::FieldErrors& errors,
                const std::string& base_path = "") const;
  // Fills "default" values of absent object properties, recursively (through properties, items
  // and $ref; not into oneOf/anyOf branches, whose choice the kind resolves).
  void FillDefaults(nlohmann::json& instance) const;
  const nlohmann::json& schema() const { return schema_; }

 private:
  void ValidateNode(const nlohmann::json& schema, const nlohmann::json& instance,
                    const std::string& path, engine::FieldErrors& errors) const;
  void ValidateNumber(const nlohmann::json& schema, const nlohmann::json& instance,
                      const std::string& path, engine::FieldErrors& errors) const;
  void ValidateString(const nlohmann::json& schema, const nlohmann::json& instance,
                      const std::string& path, engine::FieldErrors& errors) const;
  bool ValidateArray(const nlohmann::json& schema, const nlohmann::json& instance,
                     const std::string& path, engine::FieldErrors& errors) const;
  void ValidateObject(const nlohmann::json& schema, const nlohmann::json& instance,
                      const std::string& path, engine::FieldErrors& errors) const;
  void ValidateCombinators(const nlohmann::json& schema, const nlohmann::json& instance,
                           const std::string& path, engine::FieldErrors& errors) const;
  void FillNode(const nlohmann::json& schema, nlohmann::json& instance) const;
  const nlohmann::json& Resolve(const nlohmann::json& schema) const;
  // Compiled "pattern"s, built once each (compiling a regex costs far more than matching it).
  const std::regex& Pattern(const std::string& pattern) const;
  nlohmann::json schema_;
  mutable std::mutex patterns_mutex_;
  mutable std::map<std::string, std::unique_ptr<std::regex>> patterns_;
};

// "/a/b" with '~' and '/' escaped as RFC 6901 requires.
std::string JsonPointerAppend(const std::string& base, const std::string& token);

}  // namespace cablessail::jobs
