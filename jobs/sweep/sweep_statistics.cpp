// Statistics of a collected column (see sweep_statistics.hpp): the table's rows read once into
// numbers, nulls and others, then the engine's estimators.
#include "jobs/sweep/sweep_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cablessail::jobs {
namespace {

using engine::stats::Interval;
using engine::stats::kProportionMethodNames;

bool ParseNumber(const std::string& text, double& out) {
  if (text.empty() || text.size() > 64) return false;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  in >> out;
  return !in.fail() && in.eof() && std::isfinite(out);
}

Problem InvalidQuery(engine::FieldErrors errors) {
  Problem p = MakeProblem(Code::kUnprocessable, "the statistics query is invalid; see errors",
                          std::move(errors));
  p.reason = "invalid_query";
  return p;
}

void ParseEvent(const std::map<std::string, std::string>& params, StatisticsQuery& q,
                engine::FieldErrors& errors) {
  int given = 0;
  for (const char* name : {"above", "below", "equals"}) {
    const auto it = params.find(name);
    if (it == params.end()) continue;
    ++given;
    if (std::string(name) == "equals") {
      q.event = StatisticsEvent::kEquals;
      q.equals = it->second;
    } else if (!ParseNumber(it->second, q.threshold)) {
      errors.push_back({std::string("/query/") + name, "must be a finite number"});
    } else {
      q.event = std::string(name) == "above" ? StatisticsEvent::kAbove : StatisticsEvent::kBelow;
    }
  }
  if (given > 1) errors.push_back({"/query/above", "give one of above, below and equals"});
}

}  // namespace

std::variant<StatisticsQuery, Problem> ParseStatisticsQuery(
    const std::map<std::string, std::string>& params, const SweepDefinition& d) {
  engine::FieldErrors errors;
  for (const auto& [name, value] : params) {
    static const std::vector<std::string> kKnown = {"column",    "above",  "below", "equals",
                                                    "quantiles", "method", "sobol"};
    if (std::find(kKnown.begin(), kKnown.end(), name) == kKnown.end()) {
      errors.push_back({"/query/" + name, "is not a known parameter"});
    }
  }
  StatisticsQuery q;
  const auto column = params.find("column");
  if (column == params.end()) {
    errors.push_back({"/query/column", "is required: a collected column of this sweep"});
  } else if (std::none_of(d.collect.begin(), d.collect.end(),
                          [&](const auto& c) { return c.first == column->second; })) {
    std::string names;
    for (const auto& c : d.collect) names += (names.empty() ? "" : ", ") + c.first;
    errors.push_back({"/query/column", "is not a collected column of this sweep (" + names + ")"});
  } else {
    q.column = column->second;
  }
  ParseEvent(params, q, errors);
  if (const auto it = params.find("quantiles"); it != params.end()) {
    q.quantiles.clear();
    std::stringstream list(it->second);
    std::string item;
    while (std::getline(list, item, ',')) {
      double p = 0.0;
      if (!ParseNumber(item, p) || p <= 0.0 || p >= 1.0 || q.quantiles.size() >= 32) {
        errors.push_back({"/query/quantiles", "must be 1 to 32 comma-separated numbers in (0, 1)"});
        break;
      }
      q.quantiles.push_back(p);
    }
    if (q.quantiles.empty() && errors.empty()) {
      errors.push_back({"/query/quantiles", "must be 1 to 32 comma-separated numbers in (0, 1)"});
    }
  }
  if (const auto it = params.find("method"); it != params.end()) {
    const auto method = kProportionMethodNames.Parse(it->second);
    if (!method) {
      errors.push_back({"/query/method", "must be one of " + kProportionMethodNames.Names()});
    } else {
      q.method = *method;
    }
  }
  if (const auto it = params.find("sobol"); it != params.end()) {
    if (it->second != "true" && it->second != "false") {
      errors.push_back({"/query/sobol", "must be true or false"});
    } else {
      q.sobol = it->second == "true";
      if (*q.sobol && !(d.mode == SweepMode::kSample && d.sampling == Sampling::kSaltelli)) {
        errors.push_back({"/query/sobol",
                          "Sobol' indices need a sample sweep with sampling "
                          "\"saltelli\"; this sweep's design is not one"});
      }
    }
  }
  if (!errors.empty()) return InvalidQuery(std::move(errors));
  return q;
}

namespace {

// One child's value of the column: finished or not, and null, number or other.
struct Cell {
  bool finished = false;
  enum { kNull, kNumber, kOther } kind = kNull;
  double number = 0.0;
  json other;  // strings and booleans, for equals
};

bool Finished(JobState s) {
  return s == JobState::kSucceeded || s == JobState::kFailed || s == JobState::kCancelled;
}

std::vector<Cell> ReadColumn(const SweepDefinition& d, const std::vector<SweepRow>& rows,
                             const std::string& column) {
  size_t col = 0;
  while (d.collect[col].first != column) ++col;
  std::vector<Cell> cells(static_cast<size_t>(d.PointCount()));
  for (const SweepRow& row : rows) {
    if (row.index < 0 || static_cast<size_t>(row.index) >= cells.size()) continue;
    Cell& c = cells[row.index];
    c.finished = Finished(row.state);
    if (!c.finished || !row.collected) continue;
    const json values = json::parse(*row.collected, nullptr, false);
    if (!values.is_array() || col >= values.size() || values[col].is_null()) continue;
    const json& v = values[col];
    if (v.is_number()) {
      c.kind = Cell::kNumber;
      c.number = v.get<double>();
    } else {
      c.kind = Cell::kOther;
      c.other = v;
    }
  }
  return cells;
}

bool Equals(const Cell& c, const std::string& text) {
  if (c.kind == Cell::kNumber) {
    double v = 0.0;
    return ParseNumber(text, v) && v == c.number;
  }
  if (c.kind != Cell::kOther) return false;
  if (c.other.is_string()) return c.other.get<std::string>() == text;
  if (c.other.is_boolean()) return (c.other.get<bool>() ? "true" : "false") == text;
  return c.other.dump() == text;
}

// The event's outcome for a finished child (a null counts as failing the requirement).
bool EventHolds(const Cell& c, const StatisticsQuery& q) {
  switch (q.event) {
    case StatisticsEvent::kAbove:
      return c.kind == Cell::kNull || c.number > q.threshold;
    case StatisticsEvent::kBelow:
      return c.kind == Cell::kNumber && c.number < q.threshold;
    case StatisticsEvent::kEquals:
      return Equals(c, q.equals);
    case StatisticsEvent::kNone:
      break;
  }
  return false;
}

json Pair(const Interval& i) { return json::array({i.low, i.high}); }

json Exceedance(const std::vector<Cell>& cells, const StatisticsQuery& q) {
  std::vector<bool> events;
  for (const Cell& c : cells) {
    if (c.finished) events.push_back(EventHolds(c, q));
  }
  const long long n = static_cast<long long>(events.size());
  const long long k = std::count(events.begin(), events.end(), true);
  json e = json::object();
  if (q.event == StatisticsEvent::kEquals) {
    e["equals"] = q.equals;
  } else {
    e[q.event == StatisticsEvent::kAbove ? "above" : "below"] = q.threshold;
  }
  e["events"] = k;
  e["trials"] = n;
  e["missing_counts_as"] = q.event == StatisticsEvent::kAbove ? "event" : "no_event";
  e["method"] = kProportionMethodNames.Name(q.method);
  if (n == 0) {
    e["probability"] = nullptr;
    e["ci95"] = nullptr;
    return e;
  }
  e["probability"] = static_cast<double>(k) / static_cast<double>(n);
  e["ci95"] = Pair(engine::stats::ProportionInterval(k, n, 0.95, q.method));
  json rows = json::array();
  for (const auto& r : engine::stats::ProportionConvergence(events, 0.95, q.method)) {
    rows.push_back({r.samples, r.probability, r.ci.low, r.ci.high});
  }
  e["convergence"] = {{"columns", {"samples", "probability", "ci_low", "ci_high"}}, {"rows", rows}};
  return e;
}

// Sobol' indices from the complete base samples (all d + 2 rows finished with a number).
json SobolJson(const SweepDefinition& d, const std::vector<Cell>& cells, int& used) {
  const size_t dims = d.axes.size(), per = dims + 2;
  std::vector<double> f_a, f_b;
  std::vector<std::vector<double>> f_ab(dims);
  for (size_t j = 0; (j + 1) * per <= cells.size(); ++j) {
    bool complete = true;
    for (size_t r = 0; r < per; ++r)
      complete = complete && cells[j * per + r].kind == Cell::kNumber;
    if (!complete) continue;
    f_a.push_back(cells[j * per].number);
    f_b.push_back(cells[j * per + 1].number);
    for (size_t i = 0; i < dims; ++i) f_ab[i].push_back(cells[j * per + 2 + i].number);
  }
  used = static_cast<int>(f_a.size());
  if (f_a.size() < 2) return nullptr;
  const auto indices =
      engine::stats::SobolIndices(f_a, f_b, f_ab, kStatisticsBootstrapResamples, 0.95, d.seed);
  json out = json::object();
  for (size_t i = 0; i < dims; ++i) {
    out[d.axes[i].path] = {{"first", indices[i].first},
                           {"total", indices[i].total},
                           {"first_ci95", Pair(indices[i].first_ci)},
                           {"total_ci95", Pair(indices[i].total_ci)}};
  }
  return out;
}

}  // namespace

std::variant<json, Problem> SweepStatistics(const SweepDefinition& d,
                                            const std::vector<SweepRow>& rows,
                                            const StatisticsQuery& q) {
  const std::vector<Cell> cells = ReadColumn(d, rows, q.column);
  long long count = 0, missing = 0;
  std::vector<double> numbers;
  bool other = false, complete = static_cast<int>(rows.size()) == d.PointCount();
  for (const Cell& c : cells) {
    complete = complete && c.finished;
    if (!c.finished) continue;
    ++count;
    if (c.kind == Cell::kNull) ++missing;
    if (c.kind == Cell::kNumber) numbers.push_back(c.number);
    if (c.kind == Cell::kOther) other = true;
  }
  if (other && (q.event == StatisticsEvent::kAbove || q.event == StatisticsEvent::kBelow)) {
    const std::string param = q.event == StatisticsEvent::kAbove ? "above" : "below";
    return InvalidQuery({{"/query/" + param, "needs a numeric column; " + q.column +
                                                 " holds values that are not numbers"}});
  }
  json out = {{"column", q.column},   {"count", count},           {"missing", missing},
              {"complete", complete}, {"mean", nullptr},          {"sd", nullptr},
              {"quantiles", nullptr}, {"quantiles_ci95", nullptr}};
  if (!numbers.empty() && !other) {
    const auto m = engine::stats::SampleMoments(numbers);
    out["mean"] = m.mean;
    out["sd"] = m.sd;
    json qs = json::object(), cis = json::object();
    for (const auto& e : engine::stats::BootstrapQuantiles(
             std::move(numbers), q.quantiles, kStatisticsBootstrapResamples, 0.95, d.seed)) {
      const std::string key = json(e.p).dump();
      qs[key] = e.value;
      cis[key] = Pair(e.ci);
    }
    out["quantiles"] = qs;
    out["quantiles_ci95"] = cis;
  }
  out["bootstrap"] = {
      {"resamples", kStatisticsBootstrapResamples}, {"seed", d.seed}, {"interval", "percentile"}};
  if (q.event != StatisticsEvent::kNone) {
    json e = Exceedance(cells, q);
    if (e.contains("convergence")) {
      out["convergence"] = e["convergence"];
      e.erase("convergence");
    }
    out["exceedance"] = std::move(e);
  }
  const bool saltelli = d.mode == SweepMode::kSample && d.sampling == Sampling::kSaltelli;
  if (saltelli && q.sobol.value_or(true) && !other) {
    int used = 0;
    out["sobol"] = SobolJson(d, cells, used);
    out["sobol_base_samples"] = used;
  }
  return out;
}

}  // namespace cablessail::jobs
