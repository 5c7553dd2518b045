// Job kinds and presets: what can be submitted, with its schemas, and the named inputs.
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"
#include "jobs/kinds/presets.hpp"

namespace cablessail::api::handlers {

void ListKinds(Call& call) {
  json items = json::array();
  for (const auto* kind : call.service().kinds().All()) {
    items.push_back({{"name", kind->name()},
                     {"summary", kind->summary()},
                     {"default_timeout_s", kind->default_timeout_s()},
                     {"links", {{"self", "/v1/kinds/" + kind->name()}}}});
  }
  SendJson(call.res, 200, {{"items", items}});
}

void GetKind(Call& call) {
  const auto* kind = call.service().kinds().Find(call.param(0));
  if (kind == nullptr) {
    return SendProblem(call.res,
                       jobs::MakeProblem(jobs::Code::kNotFound, "no kind " + call.param(0)));
  }
  SendJson(call.res, 200,
           {{"name", kind->name()},
            {"summary", kind->summary()},
            {"default_timeout_s", kind->default_timeout_s()},
            {"spec_schema", kind->spec_schema().schema()},
            {"result_schema", kind->result_schema().schema()}});
}

void ListPresets(Call& call) { SendJson(call.res, 200, jobs::PresetsJson()); }

}  // namespace cablessail::api::handlers
