// Kind design_search (issue 23): the passing boundary along one variable, the constrained optimum
// over several, or the FORM reliability index, over the specs of any other kind. JSON -> a
// DesignProblem (design_search_spec.cpp) -> one engine/search call over a batch evaluator that
// runs the other kinds through the registry (design_search_eval.cpp) -> the result document
// (design_search_result.cpp). See docs/design_search.md.
#include "jobs/kinds/design_search.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

class DesignSearchKind final : public JobKind {
 public:
  DesignSearchKind()
      : JobKind("design_search",
                "The passing boundary, the constrained optimum or the FORM reliability index of "
                "other kinds' designs (bracket + Brent or bisection, NLopt COBYLA, HL-RF)",
                3600) {}

 protected:
  void DoNormalize(json& spec, engine::FieldErrors& errors) const override {
    design::ParseDesignSpec(spec, errors, true);
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    json copy = spec;
    engine::FieldErrors errors;
    const auto problem = design::ParseDesignSpec(copy, errors, false);
    if (!problem)
      throw JobFailure{"invalid_spec",
                       errors.empty() ? "invalid" : errors[0].path + " " + errors[0].message};
    return design::RunDesignSearch(*problem, context);
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeDesignSearchKind() { return std::make_unique<DesignSearchKind>(); }

}  // namespace cablessail::jobs
