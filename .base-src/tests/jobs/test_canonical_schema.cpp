#include <gtest/gtest.h>

#include <limits>

#include "jobs/core/canonical.hpp"
#include "jobs/core/schema.hpp"

namespace cablessail::jobs {
namespace {

using nlohmann::json;

TEST(Sha256, MatchesFips180Vectors) {
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Canonical, KeyOrderDoesNotChangeTheHash) {
  const json a = json::parse(R"({"b": 1, "a": {"y": [1, 2.5], "x": true}})");
  const json b = json::parse(R"({"a": {"x": true, "y": [1, 2.5]}, "b": 1})");
  EXPECT_EQ(CanonicalJson(a), CanonicalJson(b));
  EXPECT_EQ(SpecHash("k", a), SpecHash("k", b));
  EXPECT_NE(SpecHash("k", a), SpecHash("other", a));
  EXPECT_EQ(CanonicalJson(a), R"({"a":{"x":true,"y":[1,2.5]},"b":1})");
}

class SchemaTest : public ::testing::Test {
 protected:
  SchemaValidator validator{json::parse(R"({
    "type": "object", "required": ["n"], "additionalProperties": false,
    "properties": {
      "n": {"type": "integer", "minimum": 1, "maximum": 10},
      "r": {"type": "number", "exclusiveMinimum": 0, "default": 0.5},
      "mode": {"enum": ["a", "b"], "default": "a"},
      "list": {"type": "array", "items": {"$ref": "#/$defs/pos"}, "minItems": 1},
      "sub": {"type": "object", "additionalProperties": false,
              "properties": {"k": {"type": "string", "pattern": "^[a-z]+$", "default": "z"}}},
      "choice": {"oneOf": [{"type": "object", "required": ["p"], "additionalProperties": false,
                             "properties": {"p": {"type": "number"}}},
                            {"type": "object", "required": ["q"], "additionalProperties": false,
                             "properties": {"q": {"type": "number"}}}]}
    },
    "$defs": {"pos": {"type": "number", "minimum": 0}}
  })")};

  engine::FieldErrors Check(const std::string& text) {
    engine::FieldErrors errors;
    validator.Validate(json::parse(text), errors);
    return errors;
  }
};

TEST_F(SchemaTest, AcceptsValidInstance) {
  EXPECT_TRUE(
      Check(
          R"({"n": 3, "r": 1.5, "mode": "b", "list": [0, 2], "sub": {"k": "ab"}, "choice": {"q": 1}})")
          .empty());
  EXPECT_TRUE(Check(R"({"n": 3.0})").empty()) << "3.0 is an integer in JSON Schema";
}

TEST_F(SchemaTest, NamesEachViolation) {
  const auto errors =
      Check(R"({"n": 0, "r": 0, "mode": "c", "list": [1, -1], "extra": 1, "sub": {"k": "A"}})");
  std::map<std::string, std::string> by_path;
  for (const auto& e : errors) by_path[e.path] = e.message;
  EXPECT_EQ(by_path["/n"], "must be >= 1");
  EXPECT_EQ(by_path["/r"], "must be > 0");
  EXPECT_EQ(by_path["/mode"], R"(must be one of ["a","b"])");
  EXPECT_EQ(by_path["/list/1"], "must be >= 0");
  EXPECT_EQ(by_path["/extra"], "is not a known field");
  EXPECT_EQ(by_path["/sub/k"], "must match the pattern ^[a-z]+$");
  EXPECT_EQ(errors.size(), 6u);
}

TEST_F(SchemaTest, RequiredTypeAndNonFinite) {
  auto errors = Check(R"({})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/n");
  EXPECT_EQ(errors[0].message, "is required");
  errors = Check(R"({"n": "3"})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "must be of type integer, is string");
  EXPECT_THROW({ [[maybe_unused]] const json refused = json::parse(R"({"r": 1e999})"); },
               json::exception)
      << "the parser refuses overflow";
  errors.clear();
  validator.Validate(json{{"n", 2}, {"r", std::numeric_limits<double>::infinity()}}, errors);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/r");
  EXPECT_EQ(errors[0].message, "must be a finite number");
}

TEST_F(SchemaTest, OneOfReportsTheClosestBranch) {
  const auto errors = Check(R"({"n": 1, "choice": {"p": "x"}})");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/choice/p");
  EXPECT_FALSE(Check(R"({"n": 1, "choice": {"p": 1, "q": 2}})").empty());
}

TEST_F(SchemaTest, FillsDefaults) {
  json instance = json::parse(R"({"n": 2, "sub": {}})");
  validator.FillDefaults(instance);
  EXPECT_EQ(instance["r"], 0.5);
  EXPECT_EQ(instance["mode"], "a");
  EXPECT_EQ(instance["sub"]["k"], "z");
  EXPECT_FALSE(instance.contains("list"));
}

TEST(JsonPointer, EscapesTildeAndSlash) {
  EXPECT_EQ(JsonPointerAppend("/a", "b/c~d"), "/a/b~1c~0d");
}

}  // namespace
}  // namespace cablessail::jobs
