// The OpenAPI description of POST /v1/jobs/{id}/predict (api/handlers/predict.cpp,
// jobs/kinds/predict.hpp).
#include "api/openapi_parts.hpp"
#include "jobs/kinds/predict.hpp"

namespace cablessail::api::openapi {
namespace {

json NumberRows(const std::string& description, const std::string& unit, bool bounded) {
  json rows = {{"type", "array"},
               {"items", {{"type", "array"}, {"items", {{"type", "number"}}}}},
               {"x-unit", unit},
               {"description", description}};
  if (bounded) {
    rows["minItems"] = 1;
    rows["maxItems"] = jobs::kMaxPredictRows;
  }
  return rows;
}

json Names(const std::string& description) {
  return {{"type", "array"}, {"items", {{"type", "string"}}}, {"description", description}};
}

}  // namespace

void AddPredictSchemas(json& schemas) {
  schemas["PredictRequest"] = {
      {"type", "object"},
      {"required", {"inputs"}},
      {"additionalProperties", false},
      {"description", "The inputs to predict the outputs of, as a table"},
      {"properties",
       {{"inputs",
         {{"type", "object"},
          {"required", {"columns", "rows"}},
          {"additionalProperties", false},
          {"description", "A table of the model's inputs"},
          {"properties",
           {{"columns",
             Names("The model's inputs, each once, in any order (nn_fk: tension_0_n, "
                   "tension_180_n, cable_displacement_0_m, cable_displacement_180_m; fk_poly: "
                   "the abscissae of its chosen fits, tension_n and/or cable_displacement_m)")},
            {"rows",
             NumberRows("One row per pose: a finite number per column, in the "
                        "columns' order (1 to 10,000 rows)",
                        "of each column (SI: N for a tension, m for a displacement)", true)}}}}}}}};
  schemas["Prediction"] = {
      {"type", "object"},
      {"required", {"job", "kind", "columns", "rows", "outside_training_range", "training_range"}},
      {"additionalProperties", false},
      {"description",
       "What the job's stored model predicts: computed as the training run computed the numbers "
       "it reports, so its validation inputs predict its reported RMSEs exactly"},
      {"properties",
       {{"job", Str("The job whose model predicted")},
        {"kind", {{"enum", {"nn_fk", "fk_poly"}}, {"description", "The job's kind"}}},
        {"columns", Names("The predicted outputs (nn_fk: the tip pose x1_m ... qz; fk_poly: "
                          "its fitted pose components)")},
        {"rows",
         NumberRows("One row per input row, in the columns' order",
                    "of each column (m for a position, 1 for a quaternion component)", false)},
        {"outside_training_range",
         {{"type", "array"},
          {"items", {{"type", {"array", "null"}}, {"items", {{"type", "string"}}}}},
          {"description",
           "Per input row, the input columns whose value lies outside the least and greatest "
           "value of the training data ([] inside it; null when the stored model does not know "
           "its range)"}}},
        {"training_range",
         {{"type", {"object", "null"}},
          {"required", {"columns", "min", "max"}},
          {"additionalProperties", false},
          {"description", "The training data's range per input (null: not stored)"},
          {"properties",
           {{"columns", Names("The inputs, in the order of min and max")},
            {"min",
             {{"type", "array"},
              {"items", {{"type", "number"}}},
              {"x-unit", "of each input (N or m)"},
              {"description", "Least training value per input"}}},
            {"max",
             {{"type", "array"},
              {"items", {{"type", "number"}}},
              {"x-unit", "of each input (N or m)"},
              {"description", "Greatest training value per input"}}}}}}}}}};
}

void AddPredictPaths(json& paths) {
  json op = Operation(
      "predictJob", "What a succeeded nn_fk or fk_poly job's stored model predicts for new inputs",
      {{"200", JsonResponse("The predicted outputs, with the range flags", Ref("Prediction"))},
       {"404", ProblemResponse("No such job (or another project's)")},
       {"413", ProblemResponse("Body larger than --max-body-bytes")},
       {"415", ProblemResponse("Not JSON")},
       {"429", ProblemResponse("This token calls faster than its submission rate limit (predict "
                               "counts against it); Retry-After says when to try again")},
       {"409", ProblemResponse("The job has not succeeded: errors[] names /state (Retry-After: "
                               "1 while it is queued or running)")},
       {"422", ProblemResponse("A kind that does not predict (/kind), or inputs that do not fit "
                               "the model: a wrong, missing or repeated column "
                               "(/inputs/columns/N), a ragged row (/inputs/rows/N), a cell that "
                               "is not a finite number (/inputs/rows/N/M), too many rows "
                               "(/inputs/rows)")}},
      {IdParam("Job id")});
  op["requestBody"] = {{"required", true}, {"content", JsonContent(Ref("PredictRequest"))}};
  paths["/v1/jobs/{id}/predict"]["post"] = std::move(op);
}

}  // namespace cablessail::api::openapi
