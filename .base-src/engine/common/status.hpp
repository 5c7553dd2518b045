// Status types shared by every engine model: validation errors that name the field and the rule,
// solver verdicts, and the progress/cancel callback. Status lives in the core; exceptions only at
// the edges (jobs/ and api/ turn these into problem+json).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace cablessail::engine {

// One violated constraint. `path` is a JSON-pointer-like path relative to the struct being
// validated ("/length_m"); callers prefix it with where the struct sits in the spec.
struct FieldError {
  std::string path;
  std::string message;
};
using FieldErrors = std::vector<FieldError>;

// Appends `inner` to `out` with every path prefixed by `prefix` (e.g. "/boom").
inline void AppendErrors(FieldErrors& out, const std::string& prefix, const FieldErrors& inner) {
  for (const auto& e : inner) out.push_back({prefix + e.path, e.message});
}

// How an iterative solve ended (after Ceres' Solver::Summary). Failure is a verdict, never a NaN.
struct Verdict {
  bool converged = false;
  int iterations = 0;
  double residual = 0.0;
  std::string message;
};

// Called by long loops with the fraction done in [0, 1]. Returning false asks the loop to stop
// at the next safe point (cooperative cancellation, after Ceres' IterationCallback).
using ProgressCallback = std::function<bool(double fraction_done)>;

// Thrown by engine loops when the progress callback asked to stop.
struct Cancelled {};

}  // namespace cablessail::engine
