#include "jobs/core/schema.hpp"

#include <cmath>
#include <regex>
#include <stdexcept>

namespace cablessail::jobs {

using nlohmann::json;

std::string JsonPointerAppend(const std::string& base, const std::string& token) {
  std::string out = base + "/";
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

std::string TypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "integer";
    case json::value_t::number_float:
      return "number";
    case json::value_t::string:
      return "string";
    case json::value_t::array:
      return "array";
    case json::value_t::object:
      return "object";
    default:
      return "unknown";
  }
}

bool HasType(const json& v, const std::string& type) {
  if (type == "number") return v.is_number();
  if (type == "integer") {
    if (v.is_number_integer()) return true;
    if (v.is_number_float()) {
      const double d = v.get<double>();
      return std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.007199254740992e15;
    }
    return false;
  }
  return TypeName(v) == type;
}

std::string NumberText(double d) {
  json j = d;
  if (d == std::floor(d) && std::fabs(d) < 1e15) j = static_cast<long long>(d);
  return j.dump();
}

}  // namespace

SchemaValidator::SchemaValidator(json schema) : schema_(std::move(schema)) {}

SchemaValidator::~SchemaValidator() = default;

const std::regex& SchemaValidator::Pattern(const std::string& pattern) const {
  std::lock_guard lock(patterns_mutex_);
  auto it = patterns_.find(pattern);
  if (it == patterns_.end())
    it = patterns_.emplace(pattern, std::make_unique<std::regex>(pattern)).first;
  return *it->second;
}

const json& SchemaValidator::Resolve(const json& schema) const {
  const json* node = &schema;
  for (int depth = 0; depth < 16 && node->is_object() && node->contains("$ref"); ++depth) {
    const std::string ref = (*node)["$ref"].get<std::string>();
    if (ref.rfind("#", 0) != 0) throw std::runtime_error("unsupported $ref " + ref);
    node = &schema_.at(json::json_pointer(ref.substr(1)));
  }
  return *node;
}

void SchemaValidator::Validate(const json& instance, engine::FieldErrors& errors,
                               const std::string& base_path) const {
  ValidateNode(schema_, instance, base_path, errors);
}

void SchemaValidator::ValidateNode(const json& raw_schema, const json& v, const std::string& path,
                                   engine::FieldErrors& errors) const {
  const json& s = Resolve(raw_schema);
  if (s.is_boolean()) {
    if (!s.get<bool>()) errors.push_back({path, "is not allowed"});
    return;
  }
  if (v.is_number_float() && !std::isfinite(v.get<double>())) {
    errors.push_back({path, "must be a finite number"});
    return;
  }
  if (s.contains("type")) {
    const json& t = s["type"];
    bool ok = false;
    std::string expected;
    if (t.is_string()) {
      ok = HasType(v, t.get<std::string>());
      expected = t.get<std::string>();
    } else {
      for (const auto& one : t) {
        ok = ok || HasType(v, one.get<std::string>());
        expected += (expected.empty() ? "" : " or ") + one.get<std::string>();
      }
    }
    if (!ok) {
      errors.push_back({path, "must be of type " + expected + ", is " + TypeName(v)});
      return;
    }
  }
  if (s.contains("const") && v != s["const"]) {
    errors.push_back({path, "must be " + s["const"].dump()});
  }
  if (s.contains("enum")) {
    bool found = false;
    for (const auto& option : s["enum"]) found = found || option == v;
    if (!found) errors.push_back({path, "must be one of " + s["enum"].dump()});
  }
  ValidateNumber(s, v, path, errors);
  ValidateString(s, v, path, errors);
  if (v.is_array() && !ValidateArray(s, v, path, errors)) return;
  if (v.is_object()) ValidateObject(s, v, path, errors);
  ValidateCombinators(s, v, path, errors);
}

void SchemaValidator::ValidateNumber(const json& s, const json& v, const std::string& path,
                                     engine::FieldErrors& errors) const {
  if (!v.is_number()) return;
  const double d = v.get<double>();
  if (s.contains("minimum") && d < s["minimum"].get<double>()) {
    errors.push_back({path, "must be >= " + NumberText(s["minimum"].get<double>())});
  }
  if (s.contains("maximum") && d > s["maximum"].get<double>()) {
    errors.push_back({path, "must be <= " + NumberText(s["maximum"].get<double>())});
  }
  if (s.contains("exclusiveMinimum") && d <= s["exclusiveMinimum"].get<double>()) {
    errors.push_back({path, "must be > " + NumberText(s["exclusiveMinimum"].get<double>())});
  }
  if (s.contains("exclusiveMaximum") && d >= s["exclusiveMaximum"].get<double>()) {
    errors.push_back({path, "must be < " + NumberText(s["exclusiveMaximum"].get<double>())});
  }
}

void SchemaValidator::ValidateString(const json& s, const json& v, const std::string& path,
                                     engine::FieldErrors& errors) const {
  if (!v.is_string()) return;
  const auto& str = v.get_ref<const std::string&>();
  if (s.contains("minLength") && str.size() < s["minLength"].get<size_t>()) {
    errors.push_back({path, "must have at least " + s["minLength"].dump() + " characters"});
  }
  if (s.contains("maxLength") && str.size() > s["maxLength"].get<size_t>()) {
    errors.push_back({path, "must have at most " + s["maxLength"].dump() + " characters"});
  }
  if (s.contains("pattern") && !std::regex_search(str, Pattern(s["pattern"].get<std::string>()))) {
    errors.push_back({path, "must match the pattern " + s["pattern"].get<std::string>()});
  }
}

// False when the error list is long enough to stop (a huge bad array).
bool SchemaValidator::ValidateArray(const json& s, const json& v, const std::string& path,
                                    engine::FieldErrors& errors) const {
  if (s.contains("minItems") && v.size() < s["minItems"].get<size_t>()) {
    errors.push_back({path, "must have at least " + s["minItems"].dump() + " items"});
  }
  if (s.contains("maxItems") && v.size() > s["maxItems"].get<size_t>()) {
    errors.push_back({path, "must have at most " + s["maxItems"].dump() + " items"});
  }
  size_t first_rest = 0;
  if (s.contains("prefixItems")) {
    const auto& prefix = s["prefixItems"];
    for (size_t i = 0; i < prefix.size() && i < v.size(); ++i) {
      ValidateNode(prefix[i], v[i], path + "/" + std::to_string(i), errors);
    }
    first_rest = prefix.size();
  }
  if (s.contains("items")) {
    if (s["items"].is_boolean() && !s["items"].get<bool>() && v.size() > first_rest) {
      errors.push_back({path, "must have at most " + std::to_string(first_rest) + " items"});
    } else {
      for (size_t i = first_rest; i < v.size(); ++i) {
        ValidateNode(s["items"], v[i], path + "/" + std::to_string(i), errors);
        if (errors.size() > 50) return false;  // a huge bad array need not list every item
      }
    }
  }
  return true;
}

void SchemaValidator::ValidateObject(const json& s, const json& v, const std::string& path,
                                     engine::FieldErrors& errors) const {
  if (s.contains("required")) {
    for (const auto& name : s["required"]) {
      if (!v.contains(name.get<std::string>())) {
        errors.push_back({JsonPointerAppend(path, name.get<std::string>()), "is required"});
      }
    }
  }
  if (s.contains("minProperties") && v.size() < s["minProperties"].get<size_t>()) {
    errors.push_back({path, "must have at least " + s["minProperties"].dump() + " members"});
  }
  const json* props = s.contains("properties") ? &s["properties"] : nullptr;
  for (auto it = v.begin(); it != v.end(); ++it) {
    const std::string child = JsonPointerAppend(path, it.key());
    if (s.contains("propertyNames"))
      ValidateNode(s["propertyNames"], json(it.key()), child, errors);
    if (props && props->contains(it.key())) {
      ValidateNode((*props)[it.key()], it.value(), child, errors);
    } else if (s.contains("additionalProperties")) {
      const json& extra = s["additionalProperties"];
      if (extra.is_boolean()) {
        if (!extra.get<bool>()) errors.push_back({child, "is not a known field"});
      } else {
        ValidateNode(extra, it.value(), child, errors);
      }
    }
  }
}

void SchemaValidator::ValidateCombinators(const json& s, const json& v, const std::string& path,
                                          engine::FieldErrors& errors) const {
  if (s.contains("allOf")) {
    for (const auto& sub : s["allOf"]) ValidateNode(sub, v, path, errors);
  }
  for (const char* keyword : {"oneOf", "anyOf"}) {
    if (!s.contains(keyword)) continue;
    int matches = 0;
    engine::FieldErrors best;
    bool have_best = false;
    for (const auto& sub : s[keyword]) {
      engine::FieldErrors trial;
      ValidateNode(sub, v, path, trial);
      if (trial.empty()) {
        ++matches;
      } else if (!have_best || trial.size() < best.size()) {
        best = std::move(trial);
        have_best = true;
      }
    }
    const bool one_of = std::string(keyword) == "oneOf";
    if (matches == 0) {
      // The closest alternative's errors say most about what the user meant.
      errors.insert(errors.end(), best.begin(), best.end());
    } else if (one_of && matches > 1) {
      errors.push_back({path, "matches more than one of the allowed forms"});
    }
  }
}

void SchemaValidator::FillDefaults(json& instance) const { FillNode(schema_, instance); }

void SchemaValidator::FillNode(const json& raw_schema, json& v) const {
  const json& s = Resolve(raw_schema);
  if (!s.is_object()) return;
  if (v.is_object() && s.contains("properties")) {
    for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it) {
      // A default may sit beside a $ref (2020-12 allows siblings) or in the referenced schema.
      const json& raw = it.value();
      const json& prop = Resolve(raw);
      if (!v.contains(it.key())) {
        if (raw.is_object() && raw.contains("default")) {
          v[it.key()] = raw["default"];
        } else if (prop.is_object() && prop.contains("default")) {
          v[it.key()] = prop["default"];
        }
      }
      if (v.contains(it.key())) FillNode(it.value(), v[it.key()]);
    }
  }
  if (v.is_array() && s.contains("items") && s["items"].is_object()) {
    for (auto& item : v) FillNode(s["items"], item);
  }
  if (s.contains("allOf")) {
    for (const auto& sub : s["allOf"]) FillNode(sub, v);
  }
}

}  // namespace cablessail::jobs
