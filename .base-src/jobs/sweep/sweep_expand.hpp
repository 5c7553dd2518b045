// Internal to jobs/sweep/: the expansion of a definition into points (one function per mode) and
// into normalised children, shared by the parser (a request's new points) and the definition.
#pragma once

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

}  // namespace cablessail::jobs
