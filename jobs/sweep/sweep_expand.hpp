// Internal to jobs/sweep/: the expansion of a definition into points (one function per mode) and
// into normalised children, shared by the parser (a request's new points) and the definition.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {

// Axis values from a grid/zip range, ascending.
std::vector<double> RangeValues(const AxisRange& r);
// How many points one grid block (a [begin, end) slice of every axis) holds.
long long GridBlockSize(const std::vector<std::pair<int, int>>& block);
// Builds and normalises the children of `points` (indices from `first_index`); errors name the
// point and the request field.
std::variant<std::vector<SweepChild>, Problem> MakeChildren(const SweepDefinition& d,
                                                            const JobKind& kind,
                                                            const std::vector<json>& points,
                                                            int first_index);

// A sample axis' {"type", parameters} at request pointer `at` (jobs/sweep/sweep_distribution.cpp);
// relative_sd is resolved into sd. The stored form (DistributionJson) parses back to the same.
std::optional<engine::stats::Distribution> ParseDistribution(const json& j, const std::string& at,
                                                             engine::FieldErrors& errors);
json DistributionJson(const engine::stats::Distribution& d);

}  // namespace cablessail::jobs
