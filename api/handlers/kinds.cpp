// Job kinds and presets: what can be submitted, with its schemas, and the named inputs.
#include "api/handlers/handlers.hpp"
#include "api/http_problem.hpp"
#include "jobs/kinds/presets.hpp"

namespace cablessail::api::handlers {

namespace {

// The spec's top-level properties in the order its schema file writes them (a parsed json
// object's keys are sorted, so a form built from spec_schema alone loses it); a kind whose
// schema is not a compiled-in file (a test's) lists its schema's properties.
json SpecOrder(const jobs::JobKind& kind) {
  json order = json::array();
  const auto& files = jobs::EmbeddedSchemas();
  const auto file = files.find(kind.name() + ".spec.json");
  if (file == files.end()) {
    const json& schema = kind.spec_schema().schema();
    if (schema.contains("properties")) {
      for (const auto& item : schema["properties"].items()) order.push_back(item.key());
    }
    return order;
  }
  const auto ordered = nlohmann::ordered_json::parse(file->second);
  if (ordered.contains("properties")) {
    for (const auto& item : ordered["properties"].items()) order.push_back(item.key());
  }
  return order;
}

}  // namespace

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
            {"spec_order", SpecOrder(*kind)},
            {"result_schema", kind->result_schema().schema()}});
}

void ListPresets(Call& call) { SendJson(call.res, 200, jobs::PresetsJson()); }

}  // namespace cablessail::api::handlers
