// A sweep's points, one way per mode (grid blocks, zip, seeded samples), and the normalised child
// spec of every point, validated on a ThreadTeam with errors naming the point and request field.
#include "jobs/sweep/sweep_expand.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <random>
#include <thread>

#include "engine/fit/sampling.hpp"
#include "engine/stats/sequences.hpp"
#include "jobs/core/canonical.hpp"
#include "jobs/core/thread_team.hpp"
#include "jobs/core/work_budget.hpp"

namespace cablessail::jobs {

using engine::FieldErrors;

std::vector<double> RangeValues(const AxisRange& r) {
  std::vector<double> v;
  if (r.spacing == "chebyshev") {
    v = engine::ChebyshevNodes(r.from, r.to, r.points);
    std::sort(v.begin(), v.end());
    if (r.from > r.to) std::reverse(v.begin(), v.end());
  } else if (r.spacing == "log") {
    for (int i = 0; i < r.points; ++i) {
      v.push_back(r.from * std::pow(r.to / r.from, static_cast<double>(i) / (r.points - 1)));
    }
    v.back() = r.to;  // exact end point, not pow's rounding of it
  } else {
    v = engine::UniformNodes(r.from, r.to, r.points);
  }
  return v;
}

long long GridBlockSize(const std::vector<std::pair<int, int>>& block) {
  long long n = 1;
  for (const auto& [b, e] : block) n *= std::max(0, e - b);
  return n;
}

namespace {

// Platform-independent uniform [0, 1) from a 64-bit Mersenne Twister (std::mt19937_64 is fully
// specified by the standard; its distributions are not).
double Unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

json SampleValue(const SweepAxis& axis, double u) {
  if (axis.distribution) return engine::stats::DistributionQuantile(*axis.distribution, u);
  if (!axis.range) {
    const size_t k = std::min(axis.values.size() - 1, static_cast<size_t>(u * axis.values.size()));
    return axis.values[k];
  }
  const AxisRange& r = *axis.range;
  if (r.spacing == "log") {
    return std::exp(std::log(r.from) + u * (std::log(r.to) - std::log(r.from)));
  }
  return r.from + u * (r.to - r.from);
}

// The unit-cube rows of a Sobol' or Saltelli batch: the sequence continues over the batches
// (`first` samples came before), so an extended sweep holds the same points as one long draw.
std::vector<std::vector<double>> QuasiRandomRows(const SweepDefinition& d, std::uint64_t first,
                                                 int count) {
  const int n_axes = static_cast<int>(d.axes.size());
  if (d.sampling == Sampling::kSaltelli) {
    return engine::stats::SaltelliDesign(n_axes, first, count, d.seed);
  }
  return engine::stats::ScrambledSobolPoints(n_axes, first, count, d.seed);
}

// Sample batch `batch` (0 = the first submit) of `count` samples, `first` samples after the start.
void AppendSampleBatch(const SweepDefinition& d, size_t batch, std::uint64_t first, int count,
                       std::vector<json>& out) {
  const size_t n_axes = d.axes.size();
  if (d.sampling == Sampling::kSobol || d.sampling == Sampling::kSaltelli) {
    for (const auto& row : QuasiRandomRows(d, first, count)) {
      json point = json::array();
      for (size_t a = 0; a < n_axes; ++a) point.push_back(SampleValue(d.axes[a], row[a]));
      out.push_back(std::move(point));
    }
    return;
  }
  std::mt19937_64 rng(d.seed ^ (0x9e3779b97f4a7c15ULL * (batch + 1)));
  std::vector<std::vector<double>> u(n_axes, std::vector<double>(count));
  for (size_t a = 0; a < n_axes; ++a) {
    if (d.sampling == Sampling::kLatinHypercube) {
      // One point per stratum [k/n, (k+1)/n) of every axis, strata shuffled per axis.
      std::vector<int> perm(count);
      std::iota(perm.begin(), perm.end(), 0);
      for (int i = count - 1; i > 0; --i) {
        const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
        std::swap(perm[i], perm[j]);
      }
      for (int i = 0; i < count; ++i) u[a][i] = (perm[i] + Unit(rng)) / count;
    } else {
      for (int i = 0; i < count; ++i) u[a][i] = Unit(rng);
    }
  }
  for (int i = 0; i < count; ++i) {
    json point = json::array();
    for (size_t a = 0; a < n_axes; ++a) point.push_back(SampleValue(d.axes[a], u[a][i]));
    out.push_back(std::move(point));
  }
}

void AppendGridBlock(const SweepDefinition& d, const std::vector<std::pair<int, int>>& block,
                     std::vector<json>& out) {
  const size_t n_axes = d.axes.size();
  std::vector<int> at(n_axes);
  for (size_t a = 0; a < n_axes; ++a) {
    if (block[a].first >= block[a].second) return;  // an empty slice: no combinations
    at[a] = block[a].first;
  }
  for (;;) {
    json point = json::array();
    for (size_t a = 0; a < n_axes; ++a) point.push_back(d.axes[a].values[at[a]]);
    out.push_back(std::move(point));
    // Odometer, last axis fastest.
    size_t a = n_axes;
    while (a > 0) {
      --a;
      if (++at[a] < block[a].second) break;
      at[a] = block[a].first;
      if (a == 0) return;
    }
  }
}

// Maps a child-spec error path to the request field that caused it: the axis value when the
// path lies under an axis path, otherwise the base.
std::string RequestPathFor(const SweepDefinition& d, const std::string& spec_path,
                           const std::vector<int>& value_index) {
  for (size_t a = 0; a < d.axes.size(); ++a) {
    const std::string& p = d.axes[a].path;
    if (spec_path == p || spec_path.rfind(p + "/", 0) == 0) {
      if (d.axes[a].distribution) return "/axes/" + std::to_string(a) + "/distribution";
      if (d.axes[a].range) return "/axes/" + std::to_string(a) + "/range";
      return "/axes/" + std::to_string(a) + "/values/" + std::to_string(value_index[a]);
    }
  }
  return "/base" + spec_path;
}

// The index of each point's value within its axis (for error paths); -1 for sampled ranges.
std::vector<int> ValueIndices(const SweepDefinition& d, const json& point) {
  std::vector<int> idx(d.axes.size(), -1);
  for (size_t a = 0; a < d.axes.size(); ++a) {
    const auto& v = d.axes[a].values;
    const auto it = std::find(v.begin(), v.end(), point[a]);
    if (it != v.end()) idx[a] = static_cast<int>(it - v.begin());
  }
  return idx;
}

struct PointErrors {
  struct Entry {
    std::string path, message;
    int first_point = 0, count = 0;
  };
  std::vector<Entry> entries;
  std::map<std::pair<std::string, std::string>, size_t> by_key;
  int failed_points = 0;

  void Add(const std::string& path, const std::string& message, int point) {
    const auto key = std::make_pair(path, message);
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      by_key[key] = entries.size();
      entries.push_back({path, message, point, 1});
    } else {
      ++entries[it->second].count;
    }
  }
};

// Builds and normalises the children of `points` (indices from `first_index`); errors name the
// point and the request field.

}  // namespace

std::variant<std::vector<SweepChild>, Problem> MakeChildren(const SweepDefinition& d,
                                                            const JobKind& kind,
                                                            const std::vector<json>& points,
                                                            int first_index) {
  // Each point is validated on its own (in parallel; every slot is written by one thread, so the
  // outcome does not depend on the threads), then the errors are gathered in point order.
  const int n = static_cast<int>(points.size());
  std::vector<std::optional<SweepChild>> made(n);
  std::vector<FieldErrors> point_errors(n);
  const int threads =
      n < 256 ? 1 : static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 8u));
  ThreadTeam team(threads);
  team.For(n, [&](int i) {
    json spec = d.base;
    FieldErrors& errors = point_errors[i];
    for (size_t a = 0; a < d.axes.size(); ++a) {
      try {
        spec[json::json_pointer(d.axes[a].path)] = points[i][a];
      } catch (const json::exception&) {
        errors.push_back({d.axes[a].path, "cannot be set in this base spec"});
      }
    }
    std::optional<json> normalized;
    if (errors.empty()) normalized = kind.Normalize(CanonicalValue(spec), errors);
    if (normalized) errors = CheckWorkBudget(kind.name(), *normalized);  // as for a job
    if (!errors.empty() || !normalized) return;
    SweepChild child;
    child.index = first_index + i;
    child.values = CanonicalValue(points[i]);
    child.spec = CanonicalJson(*normalized);
    child.spec_hash = SpecHashOfCanonical(kind.name(), child.spec);
    child.work = JobWork(kind.name(), *normalized);
    made[i] = std::move(child);
  });
  std::vector<SweepChild> children;
  children.reserve(points.size());
  PointErrors bad;
  for (int i = 0; i < n; ++i) {
    if (made[i]) {
      children.push_back(std::move(*made[i]));
      continue;
    }
    ++bad.failed_points;
    const auto value_index = ValueIndices(d, points[i]);
    for (const auto& e : point_errors[i]) {
      bad.Add(RequestPathFor(d, e.path, value_index), "spec field " + e.path + " " + e.message,
              first_index + i);
    }
  }
  if (bad.failed_points == 0) return children;
  FieldErrors errors;
  for (const auto& e : bad.entries) {
    if (static_cast<int>(errors.size()) >= kMaxReportedPointErrors) break;
    std::string where = "point " + std::to_string(e.first_point);
    if (e.count > 1) where += " and " + std::to_string(e.count - 1) + " more";
    errors.push_back({e.path, where + ": " + e.message});
  }
  Problem p =
      MakeProblem(Code::kUnprocessable,
                  std::to_string(bad.failed_points) + " of " + std::to_string(points.size()) +
                      " sweep point(s) failed validation; nothing was queued",
                  std::move(errors));
  p.reason = "invalid_spec";
  return p;
}

int SweepDefinition::PointCount() const {
  long long n = 0;
  switch (mode) {
    case SweepMode::kGrid:
      for (const auto& b : grid_blocks) n += GridBlockSize(b);
      break;
    case SweepMode::kZip:
      n = axes.empty() ? 0 : static_cast<long long>(axes[0].values.size());
      break;
    case SweepMode::kSample:
      for (int b : sample_batches) n += static_cast<long long>(b) * PointsPerSample();
      break;
  }
  return static_cast<int>(n);
}

int SweepDefinition::PointsPerSample() const {
  return mode == SweepMode::kSample && sampling == Sampling::kSaltelli
             ? static_cast<int>(axes.size()) + 2
             : 1;
}

std::vector<json> ExpandPoints(const SweepDefinition& d) {
  std::vector<json> out;
  switch (d.mode) {
    case SweepMode::kGrid:
      for (const auto& block : d.grid_blocks) AppendGridBlock(d, block, out);
      break;
    case SweepMode::kZip:
      for (size_t i = 0; !d.axes.empty() && i < d.axes[0].values.size(); ++i) {
        json point = json::array();
        for (const auto& a : d.axes) point.push_back(a.values[i]);
        out.push_back(std::move(point));
      }
      break;
    case SweepMode::kSample:
      for (size_t b = 0, first = 0; b < d.sample_batches.size(); first += d.sample_batches[b++]) {
        AppendSampleBatch(d, b, first, d.sample_batches[b], out);
      }
      break;
  }
  return out;
}

}  // namespace cablessail::jobs
