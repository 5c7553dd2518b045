#include "engine/nn/fk_dataset.hpp"

#include "engine/boom/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

namespace cablessail::engine::nn {

FieldErrors FkDatasetOptions::Validate() const {
  FieldErrors errors;
  if (samples < 1) errors.push_back({"/samples", "must be >= 1"});
  if (!(tension_min_n >= 0.0) || !std::isfinite(tension_min_n))
    errors.push_back({"/tension_min_n", "must be a finite number >= 0"});
  if (!(tension_max_n > tension_min_n) || !std::isfinite(tension_max_n))
    errors.push_back({"/tension_max_n", "must be a finite number > tension_min_n"});
  if (distribution != Spacing::kUniformRandom && distribution != Spacing::kChebyshevRandom)
    errors.push_back({"/distribution", "must be uniform_random or chebyshev_random"});
  if (chains < 1) errors.push_back({"/chains", "must be >= 1"});
  if (samples_per_round < 1) errors.push_back({"/samples_per_round", "must be >= 1"});
  if (errors.empty()) {
    boom::StaticsLoad load;
    load.tendons = {
        {boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, tension_max_n},
        {boom::TendonRouting::kDirect, 180.0, 0.0, boom::Handedness::kRight, tension_max_n}};
    for (auto e : boom::ValidateStatics(boom, load, model, statics)) {
      if (e.path.rfind("/options", 0) == 0) e.path = "/statics" + e.path.substr(8);
      errors.push_back(std::move(e));
    }
  }
  return errors;
}

FkDataset GenerateFkDataset(const FkDatasetOptions& options, const ParallelFor& parallel_for,
                            const ProgressCallback& progress) {
  const int n = options.samples;
  FkDataset data;
  data.requested = n;
  const std::vector<double> draws = SamplePoints(options.distribution, options.tension_min_n,
                                                 options.tension_max_n, 2 * n, options.seed);
  // Solve order: by tension difference (then index), cut into `chains` contiguous chains.
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double da = draws[2 * a] - draws[2 * a + 1], db = draws[2 * b] - draws[2 * b + 1];
    return da < db || (da == db && a < b);
  });
  const int chains = std::min(options.chains, std::max(n, 1));
  Eigen::MatrixXd inputs(4, n), outputs(7, n);
  std::vector<char> converged(n, 0);
  std::vector<int> iterations(n, 0);
  // Failures per chain as (sample, message): the report names the first in draw order.
  std::vector<std::vector<std::pair<int, std::string>>> failures(chains);
  std::vector<boom::WarmStartedStatics> solvers(
      chains, boom::WarmStartedStatics(options.boom, options.model, options.statics));
  std::vector<int> next(chains), end(chains);
  for (int c = 0; c < chains; ++c) {
    next[c] = static_cast<int>(static_cast<long>(c) * n / chains);
    end[c] = static_cast<int>(static_cast<long>(c + 1) * n / chains);
  }
  const int longest = (n + chains - 1) / chains;
  for (int done = 0; done < longest; done += options.samples_per_round) {
    parallel_for(chains, [&](int c) {
      boom::StaticsLoad load;
      load.tendons = {{boom::TendonRouting::kDirect, 0.0, 0.0, boom::Handedness::kRight, 0.0},
                      {boom::TendonRouting::kDirect, 180.0, 0.0, boom::Handedness::kRight, 0.0}};
      const int stop = std::min(end[c], next[c] + options.samples_per_round);
      for (; next[c] < stop; ++next[c]) {
        const int i = order[next[c]];
        load.tendons[0].tension_n = draws[2 * i];
        load.tendons[1].tension_n = draws[2 * i + 1];
        const auto r = solvers[c].Solve(load);
        iterations[i] = r.verdict.iterations;
        if (!r.verdict.converged || r.tendon_displacement_m.size() != 2) {
          std::ostringstream m;
          m << "tensions " << draws[2 * i] << " N, " << draws[2 * i + 1]
            << " N: " << r.verdict.message;
          failures[c].emplace_back(i, m.str());
          continue;
        }
        converged[i] = 1;
        inputs.col(i) << draws[2 * i], draws[2 * i + 1], r.tendon_displacement_m[0],
            r.tendon_displacement_m[1];
        outputs.col(i) = r.tip.AsPoseVector();
      }
    });
    if (progress &&
        !progress(std::min(1.0, static_cast<double>(done + options.samples_per_round) / longest))) {
      throw Cancelled{};
    }
  }
  int kept = 0;
  for (int i = 0; i < n; ++i) kept += converged[i];
  data.inputs.resize(4, kept);
  data.outputs.resize(7, kept);
  for (int i = 0, k = 0; i < n; ++i) {
    if (converged[i]) {
      data.inputs.col(k) = inputs.col(i);
      data.outputs.col(k) = outputs.col(i);
      data.max_iterations = std::max(data.max_iterations, iterations[i]);
      ++k;
    } else {
      ++data.unconverged;
    }
  }
  int first = n;
  for (const auto& chain : failures) {
    for (const auto& [i, message] : chain) {
      if (i < first) {
        first = i;
        data.first_failure = message;
      }
    }
  }
  return data;
}

}  // namespace cablessail::engine::nn
