// The OpenAPI description of sampling-sweep distributions and of GET /v1/sweeps/{id}/statistics
// (jobs/sweep/sweep_distribution.cpp, jobs/sweep/sweep_statistics.cpp).
#include "api/openapi_parts.hpp"
#include "jobs/sweep/sweep_statistics.hpp"

namespace cablessail::api::openapi {
namespace {

// The unit of a statistic of a collected column: the column's own (the result field's x-unit in
// the kind's result schema); probabilities and Sobol' indices are dimensionless ("1").
const char* const kColumnUnit = "of the collected column (its result field's x-unit)";

json Number(const std::string& description, const std::string& unit) {
  return {{"type", "number"}, {"x-unit", unit}, {"description", description}};
}

json NullableNumber(const std::string& description, const std::string& unit) {
  return {{"type", {"number", "null"}}, {"x-unit", unit}, {"description", description}};
}

json PairOf(const std::string& description, const std::string& unit) {
  return {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 2},
          {"x-unit", unit},  {"description", description}};
}

json ByQuantile(const json& value, const std::string& description) {
  return {
      {"type", {"object", "null"}}, {"additionalProperties", value}, {"description", description}};
}

// A sample axis' distribution (jobs/sweep/sweep_distribution.cpp).
json DistributionSchema() {
  const std::string unit = "of the field at the axis' path";
  auto param = [&](const std::string& d) {
    return json{{"type", "number"}, {"x-unit", unit}, {"description", d}};
  };
  return {{"type", "object"},
          {"required", {"type"}},
          {"additionalProperties", false},
          {"description",
           "sample mode: the axis value's distribution, drawn by its inverse CDF (Boost.Math) from "
           "the sampling's unit-cube coordinate. normal: mean, sd; lognormal: mean and sd OF THE "
           "VALUE (not of its log); uniform: min, max; truncated_normal: mean, sd of the parent "
           "normal and min, max; triangular: min, mode, max. relative_sd = sd / |mean| may stand "
           "for sd. The field must be a number in the kind's schema"},
          {"properties",
           {{"type",
             {{"enum", {"normal", "lognormal", "uniform", "truncated_normal", "triangular"}},
              {"description", "The distribution"}}},
            {"mean", param("Mean (lognormal: of the value; truncated_normal: of the parent)")},
            {"sd", param("Standard deviation (> 0)")},
            {"relative_sd",
             {{"type", "number"},
              {"exclusiveMinimum", 0},
              {"x-unit", "1"},
              {"description", "sd / |mean|, instead of sd; stored as sd"}}},
            {"min", param("Lower end (min < max)")},
            {"max", param("Upper end")},
            {"mode", param("triangular: the most likely value, min ≤ mode ≤ max")}}}};
}

// The event's probability of a statistics document (with above, below or equals).
json ExceedanceSchema() {
  return {{"type", "object"},
          {"additionalProperties", false},
          {"required", {"events", "trials", "probability", "ci95", "method", "missing_counts_as"}},
          {"description", "With above, below or equals: the event's probability"},
          {"properties",
           {{"above", Number("The threshold X of value > X", kColumnUnit)},
            {"below", Number("The threshold X of value < X", kColumnUnit)},
            {"equals", {{"type", "string"}, {"description", "The value V of value = V"}}},
            {"events", {{"type", "integer"}, {"description", "Finished children with the event"}}},
            {"trials", {{"type", "integer"}, {"description", "Finished children"}}},
            {"probability", NullableNumber("events / trials (null with no trials)", "1")},
            {"ci95",
             {{"type", {"array", "null"}},
              {"items", {{"type", "number"}}},
              {"x-unit", "1"},
              {"description", "95 % interval (sound at 0 and 1)"}}},
            {"method", {{"enum", {"wilson", "clopper_pearson"}}, {"description", "Interval"}}},
            {"missing_counts_as",
             {{"enum", {"event", "no_event"}},
              {"description", "event for above; no_event for below and equals"}}}}}};
}

}  // namespace

void AddStatisticsSchemas(json& s) {
  s["SweepDistribution"] = DistributionSchema();
  const json interval = PairOf("95 % interval [low, high]", "1");
  s["SweepStatistics"] = {
      {"type", "object"},
      {"required",
       {"column", "count", "missing", "complete", "mean", "sd", "quantiles", "quantiles_ci95",
        "bootstrap"}},
      {"additionalProperties", false},
      {"description",
       "Statistics of one collected column over the finished children; partial while the sweep "
       "runs. A null value (an unreachable requirement, a failed child) counts as failing the "
       "requirement: above every X, never below X, never equal to V"},
      {"properties",
       {{"column", {{"type", "string"}, {"description", "The collected column"}}},
        {"count", {{"type", "integer"}, {"minimum", 0}, {"description", "Finished children"}}},
        {"missing",
         {{"type", "integer"},
          {"minimum", 0},
          {"description", "Finished children whose value is null (failed children included)"}}},
        {"complete", {{"type", "boolean"}, {"description", "Every child has finished"}}},
        {"mean",
         NullableNumber("Mean of the non-null values (null: none, or not numbers)", kColumnUnit)},
        {"sd",
         NullableNumber("Sample standard deviation (n − 1) of the non-null values", kColumnUnit)},
        {"quantiles", ByQuantile({{"type", "number"}, {"x-unit", kColumnUnit}},
                                 "{p: value}: linear interpolation between order statistics "
                                 "(type 7) of the non-null values")},
        {"quantiles_ci95", ByQuantile(PairOf("95 % interval [low, high]", kColumnUnit),
                                      "{p: [low, high]}: percentile bootstrap")},
        {"bootstrap",
         {{"type", "object"},
          {"additionalProperties", false},
          {"required", {"resamples", "seed", "interval"}},
          {"description", "How the quantile and Sobol' intervals were made"},
          {"properties",
           {{"resamples",
             {{"type", "integer"},
              {"description", "B, resamples with replacement (" +
                                  std::to_string(jobs::kStatisticsBootstrapResamples) + ")"}}},
            {"seed", {{"type", "integer"}, {"description", "The sweep's seed"}}},
            {"interval", {{"enum", {"percentile"}}, {"description", "Percentile interval"}}}}}}},
        {"exceedance", ExceedanceSchema()},
        {"convergence",
         {{"type", "object"},
          {"additionalProperties", false},
          {"required", {"columns", "rows"}},
          {"description",
           "The running probability over the first n finished children (index order) at n = 64, "
           "128, 256, ... and at all of them"},
          {"properties",
           {{"columns",
             {{"type", "array"},
              {"items", {{"type", "string"}}},
              {"description", "samples, probability, ci_low, ci_high"}}},
            {"rows",
             {{"type", "array"},
              {"items", {{"type", "array"}, {"items", {{"type", "number"}}}}},
              {"x-unit", "1"},
              {"description", "One row per n (samples: a count; the others: probabilities)"}}}}}}},
        {"sobol",
         {{"type", {"object", "null"}},
          {"additionalProperties",
           {{"type", "object"},
            {"additionalProperties", false},
            {"required", {"first", "total", "first_ci95", "total_ci95"}},
            {"properties",
             {{"first", Number("First-order index (Saltelli 2010 estimator)", "1")},
              {"total", Number("Total index (Jansen estimator)", "1")},
              {"first_ci95", interval},
              {"total_ci95", interval}}}}},
          {"description",
           "saltelli designs only: {axis path: indices} from the complete base samples (null "
           "with fewer than 2)"}}},
        {"sobol_base_samples",
         {{"type", "integer"},
          {"description", "Base samples whose d + 2 children all have a number"}}}}}};
}

void AddStatisticsPaths(json& paths) {
  auto query = [](const std::string& name, const json& schema, const std::string& d,
                  bool required = false) { return Param(name, "query", schema, d, required); };
  paths["/v1/sweeps/{id}/statistics"]["get"] = Operation(
      "getSweepStatistics",
      "Statistics of a collected column: moments, quantiles, an event's probability, Sobol' "
      "indices",
      {{"200",
        JsonResponse("The statistics (partial while the sweep runs)", Ref("SweepStatistics"))},
       {"404", ProblemResponse("No such sweep (or another project's)")},
       {"422", ProblemResponse("Invalid query: errors[] names it as /query/<name> (a column "
                               "not collected, above/below on a column that is not numeric, "
                               "sobol=true on a design that is not saltelli)")}},
      {IdParam("Sweep id"),
       query("column", {{"type", "string"}}, "A collected column of the sweep", true),
       query("above", {{"type", "number"}, {"x-unit", kColumnUnit}},
             "The event value > X (nulls count as above)"),
       query("below", {{"type", "number"}, {"x-unit", kColumnUnit}},
             "The event value < X (one of above, below, equals)"),
       query("equals", {{"type", "string"}},
             "The event value = V (strings as text, numbers by value, true/false)"),
       query("quantiles", {{"type", "string"}, {"default", "0.05,0.5,0.95"}},
             "Comma-separated probabilities in (0, 1), at most 32"),
       query("method", {{"enum", {"wilson", "clopper_pearson"}}, {"default", "wilson"}},
             "The event probability's interval"),
       query("sobol", {{"enum", {"true", "false"}}},
             "Sobol' indices (default: on a saltelli design; true elsewhere is a 422)")});
}

}  // namespace cablessail::api::openapi
