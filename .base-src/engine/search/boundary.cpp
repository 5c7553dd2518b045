// One variable: where feasibility flips. Bracket on a grid of the bounds (one batch), then shrink
// the bracket [a infeasible, b feasible] keeping the flip inside it: an interpolated step on the
// limit state g (inverse quadratic through three points with g, else the secant through two,
// which may both lie on the feasible side when g is undefined beyond the flip) when it falls
// inside the bracket and less than half the step before last (Brent's safeguard), else k-section
// with one point per thread. A step closer than tol/2 to an end is pushed to tol/2, so the bracket
// collapses from either side as in Brent's zeroin.
#include <algorithm>
#include <cmath>

#include "engine/search/search.hpp"

namespace cablessail::engine::search {

std::optional<double> LimitState(const Evaluation& e) {
  std::optional<double> g;
  for (size_t j = 0; j < e.margins.size(); ++j) {
    if (e.margins[j]) {
      g = g ? std::min(*g, *e.margins[j]) : *e.margins[j];
    } else if (j < e.holds.size() && !e.holds[j]) {
      return std::nullopt;
    }
  }
  return g;
}

namespace {

struct Point {
  double t = 0.0;
  Evaluation e;
  std::optional<double> g;
};

// Least infeasible first: larger g, a defined g before an undefined one.
bool LessInfeasible(const Point& p, const Point& q) {
  if (p.g && q.g) return *p.g > *q.g;
  return p.g.has_value() && !q.g.has_value();
}

class BoundarySearch {
 public:
  BoundarySearch(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                 std::vector<double> x0, int index, bool feasible_above, const Options& options,
                 int& evaluations)
      : evaluate_(evaluate),
        v_(variables[index]),
        x0_(std::move(x0)),
        index_(index),
        feasible_above_(feasible_above),
        options_(options),
        evaluations_(evaluations) {}

  SearchResult Run() {
    SearchResult r;
    if (!Bracket(r)) return r;
    r.method = "bisection";
    double e_before = std::abs(a_.t - b_.t), e_last = e_before;
    while (std::abs(a_.t - b_.t) > Tolerance() && evaluations_ < options_.max_evaluations) {
      std::optional<double> t = Interpolated();
      const double width = std::abs(a_.t - b_.t);
      if (t && std::abs(*t - b_.t) < 0.5 * e_before) {
        r.method = "brent";
        e_before = e_last;
        e_last = std::abs(*t - b_.t);
        Shrink({Guard(*t)});
      } else {
        e_before = e_last = width / 2;
        Shrink(Sections());
      }
    }
    return Finish(r);
  }

 private:
  double Tolerance() const {
    if (v_.integer) return 1.0;
    return options_.tolerance * std::max(std::abs(b_.t), 1e-3 * (v_.max - v_.min));
  }

  double Snap(double t) const { return v_.integer ? std::round(t) : t; }

  std::vector<Point> EvaluateAt(const std::vector<double>& ts) {
    std::vector<std::vector<double>> points;
    for (double t : ts) {
      auto x = x0_;
      x[index_] = t;
      points.push_back(x);
    }
    const auto es = evaluate_(points);
    evaluations_ += static_cast<int>(ts.size());
    std::vector<Point> out;
    for (size_t i = 0; i < ts.size(); ++i) out.push_back({ts[i], es[i], LimitState(es[i])});
    return out;
  }

  // Grid over the bounds, ascending; a and b around the flip nearest the searched end.
  bool Bracket(SearchResult& r) {
    const int n = std::max(2, options_.parallel);
    std::vector<double> ts;
    for (int i = 0; i < n; ++i) ts.push_back(Snap(v_.min + (v_.max - v_.min) * i / (n - 1)));
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    auto grid = EvaluateAt(ts);
    if (!feasible_above_) std::reverse(grid.begin(), grid.end());
    for (const auto& p : grid) seen_.push_back(p);
    size_t first = 0;
    while (first < grid.size() && !grid[first].e.feasible) ++first;
    if (first == grid.size()) {
      const auto best = *std::min_element(grid.begin(), grid.end(), LessInfeasible);
      r.x = Full(best.t);
      r.at = best.e;
      r.method = "bracket";
      r.message = "no feasible point on the grid of " + std::to_string(grid.size()) +
                  " points over [" + std::to_string(v_.min) + ", " + std::to_string(v_.max) +
                  "] of " + v_.name + ": the least infeasible one is given";
      return false;
    }
    if (first == 0) {
      r.x = Full(grid[0].t);
      r.at = grid[0].e;
      r.found = r.converged = true;
      r.method = "bound";
      r.message = v_.name + " is feasible at its " + (feasible_above_ ? "min" : "max") + " bound";
      return false;
    }
    a_ = grid[first - 1];
    b_ = grid[first];
    return true;
  }

  // Inverse quadratic (three defined g) or secant (two) on the points nearest the flip.
  std::optional<double> Interpolated() const {
    std::vector<const Point*> pts;
    if (a_.g) pts.push_back(&a_);
    if (b_.g) pts.push_back(&b_);
    for (auto it = seen_.rbegin(); it != seen_.rend() && pts.size() < 3; ++it) {
      if (it->g && it->t != a_.t && it->t != b_.t &&
          std::none_of(pts.begin(), pts.end(), [&](const Point* p) { return *p->g == *it->g; }))
        pts.push_back(&*it);
    }
    if (!b_.g || pts.size() < 2) return std::nullopt;
    double t;
    if (pts.size() == 3) {
      const Point &p = *pts[0], &q = *pts[1], &s = *pts[2];
      const double gp = *p.g, gq = *q.g, gs = *s.g;
      t = p.t * gq * gs / ((gp - gq) * (gp - gs)) + q.t * gp * gs / ((gq - gp) * (gq - gs)) +
          s.t * gp * gq / ((gs - gp) * (gs - gq));
    } else {
      const Point &p = *pts[0], &q = *pts[1];
      if (*p.g == *q.g) return std::nullopt;
      t = q.t - *q.g * (q.t - p.t) / (*q.g - *p.g);
    }
    const double lo = std::min(a_.t, b_.t), hi = std::max(a_.t, b_.t);
    if (!std::isfinite(t) || t <= lo || t >= hi) return std::nullopt;
    return t;
  }

  // Keeps a single step at least tol/2 from both ends.
  double Guard(double t) const {
    const double h = Tolerance() / 2, dir = a_.t > b_.t ? 1.0 : -1.0;
    if (std::abs(t - b_.t) < h) t = b_.t + dir * h;
    if (std::abs(t - a_.t) < h) t = a_.t - dir * h;
    t = Snap(t);
    if (v_.integer && (t == a_.t || t == b_.t)) t = Snap((a_.t + b_.t) / 2);
    return t;
  }

  std::vector<double> Sections() const {
    const int k = std::max(1, std::min(options_.parallel, options_.max_evaluations - evaluations_));
    std::vector<double> ts;
    for (int j = 1; j <= k; ++j) {
      const double t = Snap(a_.t + (b_.t - a_.t) * j / (k + 1));
      if (t != a_.t && t != b_.t && (ts.empty() || t != ts.back())) ts.push_back(t);
    }
    if (ts.empty()) ts.push_back(Snap((a_.t + b_.t) / 2));
    return ts;
  }

  // Evaluates ts (between a and b) and keeps the flip nearest a: from a towards b, the first
  // feasible point becomes b and the point before it a.
  void Shrink(std::vector<double> ts) {
    auto pts = EvaluateAt(ts);
    for (const auto& p : pts) seen_.push_back(p);
    std::sort(pts.begin(), pts.end(), [&](const Point& p, const Point& q) {
      return std::abs(p.t - a_.t) < std::abs(q.t - a_.t);
    });
    for (const auto& p : pts) {
      if (p.e.feasible) {
        b_ = p;
        return;
      }
      a_ = p;
    }
  }

  std::vector<double> Full(double t) const {
    auto x = x0_;
    x[index_] = t;
    return x;
  }

  SearchResult Finish(SearchResult& r) {
    const double width = std::abs(a_.t - b_.t);
    r.x = Full(b_.t);
    r.at = b_.e;
    r.found = true;
    r.converged = width <= Tolerance();
    r.tolerance_reached = v_.integer ? width : width / std::max(std::abs(b_.t), 1e-300);
    r.other_side = Full(a_.t);
    r.other_side_at = a_.e;
    r.message =
        (r.converged ? "the flip of " + v_.name + " is bracketed to the tolerance"
                     : "stopped at max_evaluations before the bracket reached the tolerance") +
        std::string(" (") + r.method + ")";
    return r;
  }

  const BatchEvaluator& evaluate_;
  const Variable& v_;
  std::vector<double> x0_;
  int index_;
  bool feasible_above_;
  const Options& options_;
  int& evaluations_;
  Point a_, b_;
  std::vector<Point> seen_;
};

}  // namespace

SearchResult FindBoundary(const BatchEvaluator& evaluate, const std::vector<Variable>& variables,
                          std::vector<double> x0, int index, bool feasible_above,
                          const Options& options, int& evaluations) {
  return BoundarySearch(evaluate, variables, std::move(x0), index, feasible_above, options,
                        evaluations)
      .Run();
}

}  // namespace cablessail::engine::search
