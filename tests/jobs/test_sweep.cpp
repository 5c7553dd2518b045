// Sweep requests: expansion (grid, zip, sample), validation before anything is stored, extension,
// the table, and spec hashes that identify the computation rather than its spelling.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "jobs/core/canonical.hpp"
#include "jobs/core/csv.hpp"
#include "jobs/sweep/sweep.hpp"

namespace cablessail::jobs {
namespace {

const json kPolyBase =
    json::parse(R"({"x": [0, 1, 2, 3, 4], "y": {"a": [1, 3, 5, 7, 9]}, "orders": [1]})");

json PolySweep(json axes, const std::string& mode = "grid") {
  return {{"kind", "poly_fit"}, {"base", kPolyBase}, {"axes", std::move(axes)}, {"mode", mode}};
}

PreparedSweep Prepare(const json& request, SweepLimits limits = {}) {
  auto parsed = ParseSweepRequest(request, BuiltinKinds(), limits);
  if (auto* p = std::get_if<Problem>(&parsed)) {
    ADD_FAILURE() << p->ToJson().dump(2);
    return {};
  }
  return std::get<PreparedSweep>(parsed);
}

Problem Reject(const json& request, SweepLimits limits = {}) {
  auto parsed = ParseSweepRequest(request, BuiltinKinds(), limits);
  if (auto* p = std::get_if<Problem>(&parsed)) return *p;
  ADD_FAILURE() << "accepted: " << request.dump();
  return {};
}

bool HasError(const Problem& p, const std::string& path, const std::string& fragment) {
  for (const auto& e : p.errors) {
    if (e.path == path && e.message.find(fragment) != std::string::npos) return true;
  }
  return false;
}

std::string Errors(const Problem& p) { return p.ToJson().dump(2); }

TEST(SpecHash, NumbersHashByValueNotBySpelling) {
  // As written by hand, by Python's json.dumps (floats keep ".0") and by jq (sorted keys).
  const json by_hand = json::parse(R"({"margin": 2, "elements": 580, "x": [0.5, 1e0]})");
  const json by_python = json::parse(R"({"margin": 2.0, "elements": 580.0, "x": [0.5, 1.0]})");
  const json by_jq = json::parse(R"({"elements":580,"margin":2,"x":[0.5,1]})");
  const json exponents = json::parse(R"({"x": [5e-1, 10e-1], "elements": 5.8e2, "margin": 20e-1})");
  const std::string h = SpecHash("k", by_hand);
  EXPECT_EQ(SpecHash("k", by_python), h);
  EXPECT_EQ(SpecHash("k", by_jq), h);
  EXPECT_EQ(SpecHash("k", exponents), h);
  EXPECT_EQ(CanonicalJson(by_python), R"({"elements":580,"margin":2,"x":[0.5,1]})");
  // Different values still differ, and -0 is 0.
  EXPECT_NE(SpecHash("k", json::parse(R"({"margin": 2.0000000000000004})")),
            SpecHash("k", json::parse(R"({"margin": 2})")));
  EXPECT_EQ(CanonicalJson(json::parse("[-0.0, 0.1, 1e300]")), "[0,0.1,1e+300]");
}

TEST(SpecHash, SweepChildrenAndSingleJobsAgree) {
  // A sweep point and the same job posted alone are the same computation.
  auto sweep = Prepare(PolySweep({{{"path", "/orders"}, {"values", {{1, 2}, {1.0, 3.0}}}}}));
  ASSERT_EQ(sweep.children.size(), 2u);
  json spec = kPolyBase;
  spec["orders"] = {1, 3};
  engine::FieldErrors errors;
  const auto normalized = BuiltinKinds().Find("poly_fit")->Normalize(spec, errors);
  ASSERT_TRUE(normalized);
  EXPECT_EQ(sweep.children[1].spec_hash, SpecHash("poly_fit", *normalized));
}

TEST(SweepExpansion, GridIsTheProductWithTheLastAxisFastest) {
  auto s = Prepare(PolySweep({{{"path", "/orders/0"}, {"values", {1, 2, 3}}},
                              {{"path", "/y/a/4"}, {"values", {0.0, 0.2}}}}));
  ASSERT_EQ(s.children.size(), 6u);
  const auto points = ExpandPoints(s.definition);
  EXPECT_EQ(points[0], json::parse("[1, 0.0]"));
  EXPECT_EQ(points[1], json::parse("[1, 0.2]"));
  EXPECT_EQ(points[5], json::parse("[3, 0.2]"));
  for (size_t i = 0; i < s.children.size(); ++i) EXPECT_EQ(s.children[i].index, int(i));
}

TEST(SweepExpansion, ZipPairsAxesAndNeedsEqualLengths) {
  auto s = Prepare(PolySweep({{{"path", "/orders/0"}, {"values", {1, 2, 3}}},
                              {{"path", "/y/a/4"}, {"values", {0.0, 0.1, 0.2}}}},
                             "zip"));
  ASSERT_EQ(s.children.size(), 3u);
  EXPECT_EQ(ExpandPoints(s.definition)[2], json::parse("[3, 0.2]"));
  auto p = Reject(PolySweep({{{"path", "/orders/0"}, {"values", {1, 2, 3}}},
                             {{"path", "/y/a/4"}, {"values", {0.0, 0.1}}}},
                            "zip"));
  EXPECT_TRUE(HasError(p, "/axes/1", "equal length")) << Errors(p);
}

TEST(SweepExpansion, RangesUniformChebyshevLog) {
  auto s = Prepare(
      PolySweep({{{"path", "/y/a/4"}, {"range", {{"from", 0.1}, {"to", 0.5}, {"points", 5}}}}}));
  ASSERT_EQ(s.definition.axes[0].values.size(), 5u);
  EXPECT_DOUBLE_EQ(s.definition.axes[0].values[2].get<double>(), 0.3);
  s = Prepare(
      PolySweep({{{"path", "/y/a/4"},
                  {"range", {{"from", 0.01}, {"to", 0.64}, {"points", 4}, {"spacing", "log"}}}}}));
  EXPECT_NEAR(s.definition.axes[0].values[1].get<double>(), 0.04, 1e-15);
  EXPECT_EQ(s.definition.axes[0].values[3].get<double>(), 0.64);
  s = Prepare(PolySweep(
      {{{"path", "/y/a/4"},
        {"range", {{"from", 0}, {"to", 0.5}, {"points", 3}, {"spacing", "chebyshev"}}}}}));
  const auto& v = s.definition.axes[0].values;
  // Chebyshev nodes of Eq 3.2 on [0, 0.5], ascending: 0.25 (1 - cos(pi/6)), 0.25, 0.25 (1 + ...).
  EXPECT_NEAR(v[0].get<double>(), 0.25 * (1 - std::cos(M_PI / 6)), 1e-15);
  EXPECT_NEAR(v[1].get<double>(), 0.25, 1e-15);
  EXPECT_LT(v[1].get<double>(), v[2].get<double>());
}

TEST(SweepExpansion, LatinHypercubeHasOnePointPerStratumAndIsSeeded) {
  json req = PolySweep({{{"path", "/y/a/4"}, {"range", {{"from", 0}, {"to", 0.5}}}},
                        {{"path", "/orders/0"}, {"values", {0, 1, 2, 3}}}},
                       "sample");
  req["samples"] = 8;
  req["seed"] = 42;
  auto s = Prepare(req);
  ASSERT_EQ(s.children.size(), 8u);
  const auto points = ExpandPoints(s.definition);
  std::set<int> strata;
  std::map<int, int> orders;
  for (const auto& p : points) {
    strata.insert(static_cast<int>(p[0].get<double>() / 0.5 * 8));
    ++orders[p[1].get<int>()];
  }
  EXPECT_EQ(strata.size(), 8u);  // every eighth of [0, 0.5) holds exactly one point
  for (const auto& [order, count] : orders) EXPECT_EQ(count, 2) << order;  // 8 draws, 4 values
  EXPECT_EQ(ExpandPoints(Prepare(req).definition), points);                // same seed, same points
  req["seed"] = 43;
  EXPECT_NE(ExpandPoints(Prepare(req).definition), points);
  req["sampling"] = "uniform_random";
  for (const auto& p : ExpandPoints(Prepare(req).definition)) {
    EXPECT_GE(p[0].get<double>(), 0.0);
    EXPECT_LT(p[0].get<double>(), 0.5);
  }
}

TEST(SweepValidation, ABadPointNamesItsIndexAndTheAxisValue) {
  // orders entries must be 0..10: the third value of axis 0 breaks points 4 and 5.
  auto p = Reject(PolySweep({{{"path", "/orders/0"}, {"values", {1, 2, 11}}},
                             {{"path", "/y/a/4"}, {"values", {0.0, 0.2}}}}));
  EXPECT_EQ(StoredStatus(p.code), 422);
  ASSERT_FALSE(p.errors.empty()) << Errors(p);
  EXPECT_EQ(p.errors[0].path, "/axes/0/values/2") << Errors(p);
  EXPECT_NE(p.errors[0].message.find("point 4 and 1 more"), std::string::npos) << Errors(p);
  EXPECT_NE(p.detail.find("2 of 6 sweep point(s)"), std::string::npos) << p.detail;
}

TEST(SweepValidation, BaseErrorsPointIntoTheBase) {
  json req = PolySweep({{{"path", "/orders/0"}, {"values", {1, 2}}}});
  req["base"]["x"] = "not an array";
  auto p = Reject(req);
  EXPECT_TRUE(HasError(p, "/base/x", "point 0 and 1 more")) << Errors(p);
}

TEST(SweepValidation, EnvelopeRules) {
  auto p = Reject(PolySweep({{{"path", "/no_such_field"}, {"values", {1}}}}));
  EXPECT_TRUE(HasError(p, "/axes/0/path", "not a field of poly_fit specs")) << Errors(p);
  p = Reject(PolySweep(json::array()));
  EXPECT_TRUE(HasError(p, "/axes", "1 to 16 axes")) << Errors(p);
  p = Reject(PolySweep({{{"path", "/orders/0"}, {"values", json::array()}}}));
  EXPECT_TRUE(HasError(p, "/axes/0/values", "non-empty")) << Errors(p);
  p = Reject(PolySweep({{{"path", "orders"}, {"values", {1}}}}));
  EXPECT_TRUE(HasError(p, "/axes/0/path", "JSON pointer")) << Errors(p);
  p = Reject(PolySweep(
      {{{"path", "/orders"}, {"values", {{1}}}}, {{"path", "/orders/0"}, {"values", {1}}}}));
  EXPECT_TRUE(HasError(p, "/axes/1/path", "overlaps axis 0")) << Errors(p);
  p = Reject(
      PolySweep({{{"path", "/y/a/4"}, {"range", {{"from", "a"}, {"to", 1}, {"points", 3}}}}}));
  EXPECT_TRUE(HasError(p, "/axes/0/range/from", "finite number")) << Errors(p);
  p = Reject(PolySweep({{{"path", "/y/a/4"},
                         {"range", {{"from", 0}, {"to", 1}, {"points", 3}, {"spacing", "log"}}}}}));
  EXPECT_TRUE(HasError(p, "/axes/0/range", "from > 0")) << Errors(p);
  json req = PolySweep({{{"path", "/orders/0"}, {"values", {1}}}}, "sample");
  p = Reject(req);
  EXPECT_TRUE(HasError(p, "/samples", "required in sample mode")) << Errors(p);
  req = PolySweep({{{"path", "/orders/0"}, {"values", {1}}}});
  req["collect"] = {{"r2", "no-slash"}};
  req["reuse"] = "sometimes";
  req["extra"] = 1;
  p = Reject(req);
  EXPECT_TRUE(HasError(p, "/collect/r2", "JSON pointer")) << Errors(p);
  EXPECT_TRUE(HasError(p, "/reuse", "if_succeeded or never")) << Errors(p);
  EXPECT_TRUE(HasError(p, "/extra", "not a known field")) << Errors(p);
  req = PolySweep({{{"path", "/orders/0"}, {"values", {1}}}});
  req["kind"] = "nope";
  EXPECT_TRUE(HasError(Reject(req), "/kind", "registered kinds"));
}

TEST(SweepValidation, GridOverTheLimitIsRefusedBeforeExpansion) {
  json values = json::array();
  for (int i = 0; i < 1000; ++i) values.push_back(0.0001 * i);
  auto p =
      Reject(PolySweep({{{"path", "/y/a/4"}, {"values", values}},
                        {{"path", "/orders/0"}, {"values", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}},
                        {{"path", "/orders/1"}, {"values", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}}}}),
             SweepLimits{100000});
  EXPECT_TRUE(HasError(p, "/axes", "121000 points, over this server's limit of 100000"))
      << Errors(p);
}

TEST(SweepExtend, GridAddsOnlyTheNewCombinationsAfterTheOldIndices) {
  auto s = Prepare(PolySweep(
      {{{"path", "/orders/0"}, {"values", {1, 2}}}, {{"path", "/y/a/4"}, {"values", {0.0, 0.2}}}}));
  const auto before = ExpandPoints(s.definition);
  auto more = ExtendSweep(s.definition, {{"axes", {{{"path", "/orders/0"}, {"values", {3}}}}}},
                          BuiltinKinds(), {});
  ASSERT_TRUE(std::holds_alternative<PreparedSweep>(more)) << Errors(std::get<Problem>(more));
  const auto& ext = std::get<PreparedSweep>(more);
  ASSERT_EQ(ext.children.size(), 2u);
  EXPECT_EQ(ext.children[0].index, 4);
  EXPECT_EQ(ext.children[0].values, json::parse("[3, 0.0]"));
  EXPECT_EQ(ext.children[1].values, json::parse("[3, 0.2]"));
  const auto after = ExpandPoints(ext.definition);
  ASSERT_EQ(after.size(), 6u);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), after.begin()));  // old points unchanged
  // The extended definition survives a round trip through its stored JSON.
  EXPECT_EQ(ExpandPoints(SweepDefinition::FromJson(ext.definition.ToJson())), after);
  // Extending the other axis now adds the new value against all three orders.
  auto again = ExtendSweep(ext.definition, {{"axes", {{{"path", "/y/a/4"}, {"values", {0.4}}}}}},
                           BuiltinKinds(), {});
  EXPECT_EQ(std::get<PreparedSweep>(again).children.size(), 3u);
  auto bad = ExtendSweep(s.definition, {{"axes", {{{"path", "/x/0"}, {"values", {3}}}}}},
                         BuiltinKinds(), {});
  EXPECT_TRUE(HasError(std::get<Problem>(bad), "/axes/0/path", "not an axis of this sweep"));
}

TEST(SweepExtend, SamplesAppendANewSeededBatch) {
  json req = PolySweep({{{"path", "/y/a/4"}, {"range", {{"from", 0}, {"to", 0.5}}}}}, "sample");
  req["samples"] = 4;
  auto s = Prepare(req);
  auto more = ExtendSweep(s.definition, {{"samples", 3}}, BuiltinKinds(), {});
  const auto& ext = std::get<PreparedSweep>(more);
  ASSERT_EQ(ext.children.size(), 3u);
  EXPECT_EQ(ext.children[0].index, 4);
  const auto all = ExpandPoints(ext.definition);
  const auto first = ExpandPoints(s.definition);
  EXPECT_TRUE(std::equal(first.begin(), first.end(), all.begin()));
}

TEST(SweepTable, JsonAndCsvWithMissingColumnsAsNull) {
  auto s = Prepare([] {
    json r = PolySweep({{{"path", "/orders/0"}, {"values", {1, 2}}}});
    r["collect"] = {{"r2", "/fits/0/r2"}, {"note", "/summary"}};
    return r;
  }());
  std::vector<SweepRow> rows = {
      {0, "[1]", JobState::kSucceeded, "j1", R"([0.5,"a, \"b\""])", std::nullopt},
      {1, "[2]", JobState::kFailed, "j2", std::nullopt, "did_not_converge"}};
  const json table = json::parse(SweepTableJson(s.definition, rows));
  EXPECT_EQ(table["columns"],
            json::parse(R"(["index","/orders/0","note","r2","state","reason","job_id"])"));
  EXPECT_EQ(table["rows"][0], json::parse(R"([0,1,0.5,"a, \"b\"","succeeded",null,"j1"])"));
  EXPECT_EQ(table["rows"][1], json::parse(R"([1,2,null,null,"failed","did_not_converge","j2"])"));
  const std::string csv = SweepTableCsv(s.definition, rows);
  EXPECT_EQ(csv,
            "index,/orders/0,note,r2,state,reason,job_id\r\n"
            "0,1,0.5,\"a, \"\"b\"\"\",succeeded,,j1\r\n"
            "1,2,,,failed,did_not_converge,j2\r\n");
  // The streaming table and the generic {columns, rows} writer give the same bytes.
  EXPECT_EQ(csv, std::get<std::string>(TableToCsv(table)));
  EXPECT_EQ(CollectValues(json::parse(R"({"a": {"b": 3}})"), {{"x", "/a/b"}, {"y", "/a/c"}}),
            json::parse("[3, null]"));
}

TEST(SweepLocal, MissionCheckRowsEqualSingleChecksWithoutTheMemo) {
  // Boom lengths (a new memo key each) x root finding x margins (hits: curves only, then the
  // shapes Brent's searches need, made lazily, then seeded from them), run in-process through
  // the sweep's memo on one and on two threads: every collected value (each case whole, with its
  // curve) equals the same child's spec run alone without a memo, to the last digit.
  const json request = {{"kind", "mission_check"},
                        {"base",
                         {{"spacecraft", {{"preset", "solar_cruiser"}, {"boom", json::object()}}},
                          {"control", "attitude"},
                          {"boom_length", "given"},
                          {"roll_method", "trapezoid"}}},
                        {"axes",
                         {{{"path", "/spacecraft/boom/length_m"}, {"values", {27.5, 35.0, 45.0}}},
                          {{"path", "/root_finding"}, {"values", {"auto", "brent"}}},
                          {{"path", "/margin"}, {"values", {1.5, 2.0, 2.5}}}}},
                        {"collect",
                         {{"outcome", "/outcome"},
                          {"tension_n", "/required_tension_n"},
                          {"stroke_m", "/cable_displacement_m"},
                          {"deflection_m", "/boom_displacement_m"},
                          {"twist_deg", "/required_twist_deg"},
                          {"pitch_yaw", "/pitch_yaw"},
                          {"solves", "/statics_solves"},
                          {"roll", "/roll"},
                          {"summary", "/summary"}}}};
  const PreparedSweep prepared = Prepare(request);
  ASSERT_EQ(prepared.children.size(), 18u);
  const JobKind& kind = *BuiltinKinds().Find("mission_check");
  std::vector<std::string> alone;
  for (const auto& child : prepared.children) {
    const RunOutcome outcome = kind.Run(json::parse(child.spec), RunContext{});
    ASSERT_TRUE(outcome.result.has_value()) << child.spec;
    alone.push_back(CollectValues(*outcome.result, prepared.definition.collect).dump());
  }
  for (int threads : {1, 2}) {
    const auto rows = RunSweepLocally(prepared, BuiltinKinds(), threads);
    ASSERT_EQ(rows.size(), alone.size());
    for (size_t i = 0; i < rows.size(); ++i) {
      EXPECT_EQ(rows[i].state, JobState::kSucceeded);
      EXPECT_EQ(rows[i].collected.value_or(""), alone[i]) << "point " << i << ", " << threads;
    }
  }
}

TEST(SweepState, FromChildCounts) {
  SweepProgress p;
  p.queued = 3;
  EXPECT_EQ(SweepState(p, false), "queued");
  p.running = 1;
  p.running_progress = 0.5;
  EXPECT_EQ(SweepState(p, false), "running");
  EXPECT_FALSE(SweepEtaSeconds(p, 2));  // nothing measured yet
  p.succeeded = 4;
  p.mean_child_s = 2.0;
  // 3.5 children left at 2 s each on 2 lanes.
  EXPECT_DOUBLE_EQ(*SweepEtaSeconds(p, 2), 3.5);
  EXPECT_DOUBLE_EQ(SweepFraction(p), 4.5 / 8);
  p.queued = p.running = 0;
  p.running_progress = 0;
  EXPECT_EQ(SweepState(p, false), "succeeded");
  p.cancelled = 1;
  EXPECT_EQ(SweepState(p, true), "cancelled");
  EXPECT_EQ(SweepState(p, false), "failed");
}

TEST(SchemaPaths, ThroughRefsItemsAndCombinators) {
  const auto& schema = BuiltinKinds().Find("mission_check")->spec_schema().schema();
  EXPECT_TRUE(SchemaHasPath(schema, "/margin"));
  EXPECT_TRUE(SchemaHasPath(schema, "/spacecraft/boom/length_m"));
  EXPECT_TRUE(SchemaHasPath(schema, "/requirements/cases/0/sia_deg"));
  EXPECT_FALSE(SchemaHasPath(schema, "/margins"));
  EXPECT_FALSE(SchemaHasPath(schema, "/requirements/cases/0/nope"));
  EXPECT_FALSE(SchemaHasPath(schema, ""));
}

}  // namespace
}  // namespace cablessail::jobs
