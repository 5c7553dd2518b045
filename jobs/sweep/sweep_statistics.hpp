// Statistics of one collected column over a sweep's finished children: count, missing (null
// values, failed children included), mean, sd, quantiles with bootstrap intervals, the probability
// of an event (value above X, below X or equal to V) with a Wilson or Clopper–Pearson interval and
// its convergence over the samples, and on a Saltelli design the Sobol' first and total indices of
// every axis (engine/stats/estimators.hpp). Partial while children run (complete = false).
// GET /v1/sweeps/{id}/statistics and `cablessail run --statistics` both call these.
//
// A null value (an unreachable requirement: no tension within max_tension_n, a failed child)
// counts as a failure of the requirement: it is "above" every X, never "below" X and never
// "equals" V. The moments and quantiles are over the non-null values only.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/stats/estimators.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {

// Bootstrap resamples for quantile and Sobol'-index intervals (seeded with the sweep's seed).
constexpr int kStatisticsBootstrapResamples = 200;

enum class StatisticsEvent { kNone, kAbove, kBelow, kEquals };

struct StatisticsQuery {
  std::string column;
  StatisticsEvent event = StatisticsEvent::kNone;
  double threshold = 0.0;  // above / below
  std::string equals;      // equals: compared with strings as text, numbers by value, booleans
  std::vector<double> quantiles = {0.05, 0.5, 0.95};
  engine::stats::ProportionMethod method = engine::stats::ProportionMethod::kWilson;
  std::optional<bool> sobol;  // asked for explicitly (default: on a saltelli design)
};

// Query parameters column, above | below | equals, quantiles, method, sobol; errors name
// /query/<param>. Checks against `d`: the column must be collected, sobol=true needs a saltelli
// design.
std::variant<StatisticsQuery, Problem> ParseStatisticsQuery(
    const std::map<std::string, std::string>& params, const SweepDefinition& d);

// The statistics document; a 422 (naming /query/above or /query/below) when the column holds
// values that are not numbers and a numeric statistic was asked for.
std::variant<json, Problem> SweepStatistics(const SweepDefinition& d,
                                            const std::vector<SweepRow>& rows,
                                            const StatisticsQuery& q);

}  // namespace cablessail::jobs
