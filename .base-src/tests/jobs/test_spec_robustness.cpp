// Every kind, every field of its normalised spec, replaced by hostile values: the request must be
// accepted or refused with a 422 naming a field — never an exception escaping a kind (which the
// framework reports as "could not be normalised"), never a crash.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include "jobs/core/kind.hpp"
#include "jobs/core/request.hpp"

namespace cablessail::jobs {
namespace {

const std::map<std::string, json> kMinimalSpecs = {
    {"poly_fit", {{"x", {0, 1, 2, 3, 4, 5, 6}}, {"y", {{"a", {0, 1, 2, 3, 4, 5, 6}}}}}},
    {"boom_statics", {{"boom", {{"preset", "solar_cruiser"}}}, {"tendons", {{{"tension_n", 10}}}}}},
    {"tension_sweep",
     {{"boom", {{"preset", "solar_cruiser"}}},
      {"tension_n", {{"from", 0}, {"to", 10}, {"points", 5}}}}},
    {"mission_check", json::object()},
    {"motor_run", {{"duration_s", 1}}},
    {"fk_poly", {{"boom", {{"preset", "solar_cruiser"}}}}},
    {"assumed_modes", {{"boom", {{"preset", "polycarbonate_rod_3ft"}}}}},
    {"nn_fk",
     {{"boom", {{"preset", "solar_cruiser"}}},
      {"model", "ccsub"},
      {"samples", 1000},
      {"layers", 1},
      {"nodes", 4},
      {"epochs", 1},
      {"optimizer", "sgd"},
      {"seed", 1}}},
    {"prototype_compare", {{"prototype", "polycarbonate_rod_3ft"}}},
    {"design_search", json::parse(R"({"evaluate": [{"name": "b", "kind": "boom_statics",
        "base": {"boom": {"preset": "solar_cruiser"}, "tendons": [{"tension_n": 10}]}}],
      "variables": [{"name": "t", "path": "/tendons/0/tension_n", "min": 1, "max": 20}],
      "constraints": [{"result": "/tip_deflection_m", "max": 1}],
      "goal": {"maximize": "t"}, "max_evaluations": 4})")},
};

const std::vector<json> kHostile = {-1,     0,        1e308, -1e308,        2.5,
                                    "x",    nullptr,  true,  json::array(), json::object(),
                                    1e-300, 100000000};

// Calls f(pointer) for every leaf and container below `j`.
void ForEachPath(const json& j, const std::string& path,
                 const std::function<void(const std::string&)>& f) {
  if (!path.empty()) f(path);
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      ForEachPath(it.value(), path + "/" + it.key(), f);
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size() && i < 3; ++i)
      ForEachPath(j[i], path + "/" + std::to_string(i), f);
  }
}

TEST(SpecRobustness, HostileValuesAreAcceptedOrNamedNeverThrown) {
  for (const auto& entry : kMinimalSpecs) {
    // Named copies, not a structured binding: the lambda below captures them (clang 14 cannot).
    const auto& kind = entry.first;
    const auto& minimal = entry.second;
    ASSERT_NE(BuiltinKinds().Find(kind), nullptr) << kind;
    auto parsed = ParseJobRequest({{"kind", kind}, {"spec", minimal}}, BuiltinKinds());
    ASSERT_TRUE(std::holds_alternative<JobRequest>(parsed))
        << kind << ": " << std::get<Problem>(parsed).errors[0].path << " "
        << std::get<Problem>(parsed).errors[0].message;
    const json normalized = std::get<JobRequest>(parsed).spec;
    int checked = 0;
    ForEachPath(normalized, "", [&](const std::string& path) {
      for (const auto& value : kHostile) {
        json spec = normalized;
        spec[json::json_pointer(path)] = value;
        auto out = ParseJobRequest({{"kind", kind}, {"spec", spec}}, BuiltinKinds());
        ++checked;
        if (auto* p = std::get_if<Problem>(&out)) {
          EXPECT_EQ(StoredStatus(p->code), 422) << kind << path;
          ASSERT_FALSE(p->errors.empty()) << kind << path;
          for (const auto& e : p->errors) {
            EXPECT_EQ(e.message.find("could not be normalised"), std::string::npos)
                << kind << " " << path << " = " << value.dump() << ": " << e.message;
          }
        }
      }
    });
    EXPECT_GT(checked, 20) << kind;
    std::printf("%s: %d hostile specs\n", kind.c_str(), checked);
  }
}

bool AllFinite(const json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured()) {
    for (const auto& v : j) {
      if (!AllFinite(v)) return false;
    }
  }
  return true;
}

// The accepted hostile specs of the fast kinds also run: they finish or fail with a reason, and
// no non-finite number reaches the result (nlohmann would print it as null, hiding it).
TEST(SpecRobustness, AcceptedHostileSpecsRunWithoutNaN) {
  for (const std::string kind :
       {"poly_fit", "boom_statics", "tension_sweep", "motor_run", "design_search"}) {
    const auto parsed =
        ParseJobRequest({{"kind", kind}, {"spec", kMinimalSpecs.at(kind)}}, BuiltinKinds());
    const auto& request = std::get<JobRequest>(parsed);
    int ran = 0;
    ForEachPath(request.spec, "", [&](const std::string& path) {
      for (const auto& value : kHostile) {
        json spec = request.spec;
        spec[json::json_pointer(path)] = value;
        auto out = ParseJobRequest({{"kind", kind}, {"spec", spec}}, BuiltinKinds());
        auto* accepted = std::get_if<JobRequest>(&out);
        if (!accepted) continue;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
        RunContext context;
        context.progress = [&](double) { return std::chrono::steady_clock::now() < deadline; };
        const auto outcome = accepted->kind->Run(accepted->spec, context);
        ++ran;
        if (outcome.result) {
          EXPECT_TRUE(AllFinite(*outcome.result)) << kind << " " << path << " = " << value.dump();
        } else {
          EXPECT_FALSE(outcome.error.reason.empty())
              << kind << " " << path << " = " << value.dump();
          EXPECT_NE(outcome.error.reason, "error")
              << kind << " " << path << " = " << value.dump() << ": " << outcome.error.detail;
        }
      }
    });
    std::printf("%s: %d accepted hostile specs run\n", kind.c_str(), ran);
  }
}

// A kind whose computation overflows: the framework fails the job rather than store a NaN.
class OverflowKind final : public JobKind {
 public:
  OverflowKind()
      : JobKind("overflow", "test kind", 10, json::parse(R"({"type": "object"})"),
                json::parse(R"({"type": "object"})")) {}

 protected:
  void DoNormalize(json&, engine::FieldErrors&) const override {}
  json DoRun(const json&, const RunContext&) const override {
    const double huge = 1e308;
    return {{"values", {1.0, huge * 10}}, {"summary", "overflowed"}};
  }
};

TEST(SpecRobustness, NonFiniteResultsFailTheJob) {
  const OverflowKind kind;
  const auto outcome = kind.Run(json::object(), RunContext{});
  EXPECT_FALSE(outcome.result);
  EXPECT_EQ(outcome.error.reason, "error");
  EXPECT_NE(outcome.error.detail.find("/values/1"), std::string::npos) << outcome.error.detail;
}

}  // namespace
}  // namespace cablessail::jobs
