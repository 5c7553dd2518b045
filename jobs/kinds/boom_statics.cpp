// Kinds boom_statics and tension_sweep: the boom statics models of engine/boom for one load case,
// or for one tendon's tension swept over a range per model and cable radius
// (engine::boom::SweepTensionGrid: warm-started continuation, ascending tension).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/boom/sweep.hpp"
#include "jobs/kinds/boom_json.hpp"
#include "jobs/kinds/kinds.hpp"

namespace cablessail::jobs {
namespace {

using engine::FieldErrors;
namespace boom = engine::boom;

boom::StaticsOptions OptionsFromJson(const json& o) {
  boom::StaticsOptions options;
  options.residual_tolerance = o.value("residual_tolerance", options.residual_tolerance);
  options.max_iterations = o.value("max_iterations", options.max_iterations);
  options.prb_joints_per_subsegment =
      o.value("prb_joints_per_subsegment", options.prb_joints_per_subsegment);
  options.cosserat_steps = o.value("cosserat_steps", options.cosserat_steps);
  if (o.contains("prb_routing"))
    options.prb_routing =
        boom::ParsePrbRouting(o["prb_routing"].get<std::string>()).value_or(options.prb_routing);
  return options;
}

boom::StaticsLoad StaticsLoadFromJson(const json& spec) {
  boom::StaticsLoad load;
  for (const auto& t : spec["tendons"]) load.tendons.push_back(TendonFromJson(t));
  if (spec.contains("gravity_m_s2")) load.gravity_m_s2 = Vec3FromJson(spec["gravity_m_s2"]);
  if (spec.contains("tip_force_n")) load.tip_force_n = Vec3FromJson(spec["tip_force_n"]);
  if (spec.contains("tip_moment_nm")) load.tip_moment_nm = Vec3FromJson(spec["tip_moment_nm"]);
  return load;
}

// The engine names load fields "/load/..."; in these specs they sit at the top level.
void AppendStaticsErrors(FieldErrors& errors, const FieldErrors& engine_errors) {
  for (auto e : engine_errors) {
    if (e.path.rfind("/load", 0) == 0) e.path = e.path.substr(5);
    errors.push_back(std::move(e));
  }
}

json Points(const std::vector<Eigen::Vector3d>& points) {
  json out = json::array();
  for (const auto& p : points) out.push_back(Vec3ToJson(p));
  return out;
}

json PoseJson(const boom::TipPose& tip) {
  const auto pose = tip.AsPoseVector();
  return json(std::vector<double>(pose.data(), pose.data() + 7));
}

class BoomStaticsKind final : public JobKind {
 public:
  BoomStaticsKind()
      : JobKind("boom_statics", "Equilibrium of a tendon-driven boom (cc, ccsub, cosserat, prb)",
                60) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    NormalizeBoomJson(spec["boom"], "/boom", errors);
    if (!errors.empty()) return;
    AppendStaticsErrors(
        errors,
        boom::ValidateStatics(BoomFromJson(spec["boom"]), StaticsLoadFromJson(spec),
                              ModelFromJson(spec["model"]), OptionsFromJson(spec["options"])));
  }

  json DoRun(const json& spec, const RunContext&) const override {
    const auto result =
        boom::SolveStatics(BoomFromJson(spec["boom"]), StaticsLoadFromJson(spec),
                           ModelFromJson(spec["model"]), OptionsFromJson(spec["options"]));
    if (!result.verdict.converged) {
      throw JobFailure{"did_not_converge", spec["model"].get<std::string>() +
                                               " did not converge after " +
                                               std::to_string(result.verdict.iterations) +
                                               " iterations: " + result.verdict.message};
    }
    std::ostringstream summary;
    summary << spec["model"].get<std::string>() << ": tip deflection " << result.tip_deflection_m
            << " m, tip at (" << result.tip.position_m.x() << ", " << result.tip.position_m.y()
            << ", " << result.tip.position_m.z() << ") m; converged in "
            << result.verdict.iterations << " iterations, residual " << result.verdict.residual;
    // A model used outside the regime where it holds says so where it is read first.
    const auto warning = result.verdict.message.find("; warning: ");
    if (warning != std::string::npos) summary << result.verdict.message.substr(warning);
    const auto& q = result.tip.quaternion_wxyz;
    return {{"tip",
             {{"position_m", Vec3ToJson(result.tip.position_m)},
              {"quaternion", {q[0], q[1], q[2], q[3]}}}},
            {"pose", PoseJson(result.tip)},
            {"tip_deflection_m", result.tip_deflection_m},
            {"tip_twist_rad", result.tip_twist_rad},
            {"tendon_displacement_m", result.tendon_displacement_m},
            {"disks_m", Points(result.disk_positions_m)},
            {"backbone_m", Points(result.backbone_m)},
            {"verdict", VerdictToJson(result.verdict)},
            {"summary", summary.str()}};
  }
};

class TensionSweepKind final : public JobKind {
 public:
  TensionSweepKind()
      : JobKind("tension_sweep",
                "One tendon's tension swept over a range, per model and cable radius", 600) {}

 protected:
  void DoNormalize(json& spec, FieldErrors& errors) const override {
    NormalizeBoomJson(spec["boom"], "/boom", errors);
    ValidateRange(spec["tension_n"], "/tension_n", errors);
    if (!errors.empty()) return;
    boom::StaticsLoad load;
    load.tendons.push_back(TendonFromJson(spec["tendon"]));
    load.tendons[0].tension_n = spec["tension_n"]["to"];
    for (size_t i = 0; i < spec["models"].size(); ++i) {
      FieldErrors model_errors;
      AppendStaticsErrors(model_errors,
                          boom::ValidateStatics(BoomFromJson(spec["boom"]), load,
                                                ModelFromJson(spec["models"][i]), {}));
      for (auto& e : model_errors) {
        if (e.path.rfind("/tendons/0", 0) == 0) e.path = "/tendon" + e.path.substr(10);
        errors.push_back(std::move(e));
      }
    }
    spec["tendon"].erase("tension_n");
  }

  json DoRun(const json& spec, const RunContext& context) const override {
    boom::TensionGridSpec grid;
    grid.boom = BoomFromJson(spec["boom"]);
    grid.tendon = TendonFromJson(spec["tendon"]);
    for (const auto& model : spec["models"]) grid.models.push_back(ModelFromJson(model));
    if (spec.contains("cable_radii_m"))
      grid.cable_radii_m = spec["cable_radii_m"].get<std::vector<double>>();
    grid.tensions_n = RangePoints(spec["tension_n"]);
    const auto result = boom::SweepTensionGrid(grid, [&](const boom::TensionGridProgress& p) {
      if (!context.progress(static_cast<double>(p.done) / static_cast<double>(p.total)))
        return false;
      context.report("sweep", {{"points_done", p.done},
                               {"points", p.total},
                               {"model", spec["models"][p.model]},
                               {"cable_radius_m", p.cable_radius_m}});
      return true;
    });
    json sweeps = json::array();
    for (const auto& sweep : result.sweeps) sweeps.push_back(SweepJson(spec, sweep));
    std::ostringstream summary;
    summary << sweeps.size() << " sweep(s) of " << result.tensions_n.size() << " points from "
            << spec["tension_n"]["from"].get<double>() << " to "
            << spec["tension_n"]["to"].get<double>() << " N; " << result.converged_points << " of "
            << result.total_points << " points converged";
    return {{"sweeps", sweeps}, {"summary", summary.str()}};
  }

 private:
  // One model x radius sweep as a table; an unconverged point is a row of nulls with its
  // verdict (no NaN leaves the server).
  static json SweepJson(const json& spec, const boom::TensionGridSweep& sweep) {
    static const json columns = {"tension_n",
                                 "cable_displacement_m",
                                 "tip_deflection_m",
                                 "x1_m",
                                 "x2_m",
                                 "x3_m",
                                 "qw",
                                 "qx",
                                 "qy",
                                 "qz",
                                 "converged"};
    json rows = json::array();
    for (const auto& p : sweep.points) {
      if (p.converged) {
        const auto& q = p.pose;
        rows.push_back({p.tension_n, p.cable_displacement_m, p.tip_deflection_m, q[0], q[1], q[2],
                        q[3], q[4], q[5], q[6], true});
      } else {
        json row = json::array({p.tension_n});
        for (int k = 0; k < 9; ++k) row.push_back(nullptr);
        row.push_back(false);
        rows.push_back(row);
      }
    }
    return {{"model", spec["models"][sweep.model]},
            {"cable_radius_m", sweep.cable_radius_m},
            {"table", {{"columns", columns}, {"rows", rows}}},
            {"converged_points", sweep.converged_points},
            {"points", sweep.points.size()},
            {"first_failure", sweep.first_failure ? json(*sweep.first_failure) : json(nullptr)}};
  }
};

}  // namespace

std::unique_ptr<JobKind> MakeBoomStaticsKind() { return std::make_unique<BoomStaticsKind>(); }
std::unique_ptr<JobKind> MakeTensionSweepKind() { return std::make_unique<TensionSweepKind>(); }

}  // namespace cablessail::jobs
