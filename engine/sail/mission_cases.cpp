// The mission check's cases (see mission_cases.hpp): the pitch/yaw cases of the requirement
// rows, one pitch/yaw or roll case from its curve to its result, the binding cases, the summary.
#include "engine/sail/mission_cases.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "engine/sail/mission_inversion.hpp"

namespace cablessail::engine::mission::detail {
namespace {

using Eigen::Vector3d;

// "sia35": a case's name from its SIA.
std::string SiaName(double sia_deg) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "sia%g", sia_deg);
  return buf;
}

// The thrust loss against the flat sail, in percent.
double LossPct(double fn, double fn0) { return fn0 != 0.0 ? 100.0 * (1.0 - fn / fn0) : 0.0; }

// The requirement set(s) a row comes from (the spec's set when the row does not say).
std::string From(const MissionCheckSpec& spec, const RequirementCase& c) {
  return c.from.empty() ? spec.requirements.name : c.from;
}

std::string Number(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

// Why a case is unreachable, in words that agree with its numbers: below the requirement at
// every curve point, or (the largest torque above it) the verdict's reason.
template <class CaseResult>
void UnreachableNote(std::ostream& s, const CaseResult& b, const std::string& range) {
  if (b.max_torque_found_nm < b.required_torque_nm)
    s << "unreachable (max " << b.max_torque_found_nm << " of " << b.required_torque_nm << " N m"
      << range << ")";
  else
    s << "not resolved (" << b.verdict.message << ")";
}

// The roll sail of the twist methods (simplified; trapezoid, which the tendon method's sail
// follows too) at one tip twist, loaded under any sun: made once per twist for all the suns.
class TwistRollSail {
 public:
  explicit TwistRollSail(const MissionCheckSpec& spec) : spec_(spec) {}
  void Twist(double twist_rad) {
    const double L = spec_.boom.length_m;
    if (spec_.roll_method == RollMethod::kSimplified)
      simplified_ = sail::SimplifiedRollElements(L, spec_.spreader_length_m, twist_rad);
    else
      sail::TrapezoidRollQuadrantInto(L, spec_.spreader_length_m, twist_rad, spec_.elements,
                                      Quadrant());
  }
  sail::SailLoads Loads(const Vector3d& sun) const {
    if (spec_.roll_method == RollMethod::kSimplified)
      return sail::ComputeLoads(simplified_, spec_.srp, sun);
    return sail::FourQuadrantLoads(Quadrant(), spec_.srp, sun);
  }

 private:
  // The trapezoid strips, rebuilt at every twist: one buffer per thread, so its 170 kB (580
  // strips) are not mapped and faulted in afresh for every case of every check.
  static sail::ElementArrays& Quadrant() {
    thread_local sail::ElementArrays quadrant;
    return quadrant;
  }
  const MissionCheckSpec& spec_;
  std::vector<sail::SailElement> simplified_;
};

Vector3d RollSun(const RequirementCase& row) {
  return sail::SunDirection(row.sia_deg * kDeg, 0.0, 0);
}

// A roll curve point at actuation x from the sail's loads (twist_deg set for the tendon method).
Sample RollSample(double x, std::optional<double> twist_deg, const sail::SailLoads& loads,
                  double fn0) {
  Sample s;
  s.point.actuation = x;
  if (twist_deg) s.point.twist_deg = *twist_deg;
  s.point.torque_nm = std::abs(loads.torque_nm.z());
  s.point.normal_force_n = loads.normal_force_n;
  s.point.normal_force_loss_pct = LossPct(loads.normal_force_n, fn0);
  return s;
}

}  // namespace

void SampleTwistRollCurves(const MissionCheckSpec& spec,
                           const std::vector<const RequirementCase*>& rows,
                           const std::function<void()>& tick,
                           const std::vector<std::shared_ptr<const CurveSamples>*>& curves) {
  const int points = spec.curve_points;
  TwistRollSail sail(spec);
  std::vector<double> fn0(rows.size());
  std::vector<std::vector<Sample>> grid(rows.size());
  for (int k = 0; k < points; ++k) {
    const double x = spec.max_twist_deg * k / (points - 1);  // SampleCurve's grid
    sail.Twist(x * kDeg);
    for (size_t i = 0; i < rows.size(); ++i) {
      tick();
      const auto loads = sail.Loads(RollSun(*rows[i]));
      if (k == 0) fn0[i] = loads.normal_force_n;
      grid[i].push_back(RollSample(x, std::nullopt, loads, fn0[i]));
    }
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto on_grid = [&](double x) {
      for (const auto& s : grid[i])
        if (s.point.actuation == x) return s;
      throw std::logic_error("mission check: roll curve point off its grid");
    };
    *curves[i] = SharedCurve(on_grid, spec.max_twist_deg, points, spec.twist_tolerance_deg, fn0[i]);
  }
}

std::vector<PitchYawCase> PitchYawCases(const MissionCheckSpec& spec,
                                        const std::vector<RequirementCase>& rows) {
  std::vector<PitchYawCase> cases;
  for (const auto& r : rows) {
    if (r.sia_deg == 0.0) {
      cases.push_back({SiaName(0), 0.0, 0.0, {0}, r.pitch_yaw_torque_nm, From(spec, r)});
      continue;
    }
    if (spec.control == Control::kAttitude)
      cases.push_back({SiaName(r.sia_deg) + "_clock90",
                       r.sia_deg,
                       90.0,
                       {0},
                       r.pitch_yaw_torque_nm,
                       From(spec, r)});
    cases.push_back({SiaName(r.sia_deg) + "_clock0",
                     r.sia_deg,
                     0.0,
                     {0, 2},
                     r.pitch_yaw_torque_nm,
                     From(spec, r)});
  }
  return cases;
}

PitchYawResult RunPitchYawCase(const MissionCheckSpec& spec, const PitchYawCase& c,
                               ShapeCache& bending, const std::vector<sail::SailElement>& flat,
                               const std::function<void()>& tick,
                               std::shared_ptr<const CurveSamples>& curve) {
  const double L = spec.boom.length_m;
  PitchYawResult r;
  r.name = c.name;
  r.sia_deg = c.sia_deg;
  r.clock_deg = c.clock_deg;
  r.booms_bent = static_cast<int>(c.booms.size());
  r.requirement_nm = c.requirement;
  r.requirement_source = c.from;
  r.required_torque_nm = spec.margin * c.requirement;
  const Vector3d sun = sail::SunDirection(c.sia_deg * kDeg, c.clock_deg * kDeg, 0);
  const Vector3d axis = sail::BoomNormal(0);
  const double fn0 = curve ? curve->undeformed_normal_force_n
                           : sail::ComputeLoads(flat, spec.srp, sun).normal_force_n;
  r.undeformed_normal_force_n = fn0;
  auto eval = [&](double tension) {
    Sample s;
    const auto& shape = bending.At(tension);
    tick();
    if (!shape.statics.verdict.converged) {
      s.ok = false;
      s.message = shape.statics.verdict.message;
      s.point.actuation = tension;  // the rest unset: no shape
      return s;
    }
    const auto loads =
        sail::BentPairLoads(L, shape.boom0_sides, c.booms.size() == 2, spec.srp, sun);
    s.point.actuation = tension;
    s.point.torque_nm = std::abs(loads.torque_nm.dot(axis));
    s.point.cable_displacement_m = shape.statics.tendon_displacement_m[0];
    s.point.boom_displacement_m = shape.statics.tip_deflection_m;
    s.point.normal_force_n = loads.normal_force_n;
    s.point.normal_force_loss_pct = LossPct(loads.normal_force_n, fn0);
    return s;
  };
  if (!curve) {
    curve = SharedCurve(eval, spec.max_tension_n, spec.curve_points, spec.tension_tolerance_n, fn0);
  }
  auto inv = Invert(*curve, kPitchYawColumns, eval, r.required_torque_nm, spec.tension_tolerance_n,
                    spec.root_finding, bending.options().residual_tolerance);
  r.interpolated = inv.interpolated;
  r.reachable = inv.reachable;
  r.verdict = inv.verdict;
  r.max_torque_found_nm = inv.max_torque;
  r.tension_at_max_torque_n = inv.x_at_max;
  r.largest_solvable_actuation = inv.largest_solvable;
  r.curve = ReportedCurve(inv.points, kPitchYawColumns);
  if (inv.reachable) {
    const CurvePoint& at = inv.at_x.point;
    r.required_tension_n = inv.x;
    r.cable_displacement_m = at.cable_displacement_m;
    r.boom_displacement_m = at.boom_displacement_m;
    r.normal_force_n = at.normal_force_n;
    r.normal_force_loss_pct = at.normal_force_loss_pct;
  }
  return r;
}

RollResult RunRollCase(const MissionCheckSpec& spec, const RequirementCase& row,
                       ShapeCache* twisting, const std::function<void()>& tick,
                       std::shared_ptr<const CurveSamples>& curve) {
  RollResult r;
  r.name = SiaName(row.sia_deg);
  r.sia_deg = row.sia_deg;
  r.clock_deg = 0.0;
  r.method = spec.roll_method;
  r.requirement_nm = row.roll_torque_nm;
  r.requirement_source = From(spec, row);
  r.required_torque_nm = spec.margin * row.roll_torque_nm;
  const Vector3d sun = RollSun(row);
  TwistRollSail sail(spec);
  auto loads_at = [&](double twist_rad) {
    sail.Twist(twist_rad);
    return sail.Loads(sun);
  };
  const double fn0 = curve ? curve->undeformed_normal_force_n : loads_at(0.0).normal_force_n;
  r.undeformed_normal_force_n = fn0;
  const bool tendon = spec.roll_method == RollMethod::kTendon;
  auto eval = [&](double x) {
    double twist = x * kDeg;
    if (tendon) {
      const auto& shape = twisting->At(x);
      if (!shape.statics.verdict.converged) {
        tick();
        Sample s;
        s.ok = false;
        s.message = shape.statics.verdict.message;
        s.point.actuation = x;  // the rest unset: no shape
        return s;
      }
      twist = std::abs(shape.statics.tip_twist_rad);
    }
    tick();
    return RollSample(x, tendon ? std::optional(twist / kDeg) : std::nullopt, loads_at(twist), fn0);
  };
  const double x_max = tendon ? spec.max_tension_n : spec.max_twist_deg;
  const double x_tol = tendon ? spec.tension_tolerance_n : spec.twist_tolerance_deg;
  if (!curve) {
    curve = SharedCurve(eval, x_max, spec.curve_points, x_tol, fn0);
  }
  const CurveLayout layout = tendon ? CurveLayout(kTendonRollColumns) : kTwistRollColumns;
  auto inv = Invert(*curve, layout, eval, r.required_torque_nm, x_tol, spec.root_finding,
                    tendon ? twisting->options().residual_tolerance : 0.0);
  r.interpolated = inv.interpolated;
  r.reachable = inv.reachable;
  r.verdict = inv.verdict;
  r.max_torque_found_nm = inv.max_torque;
  r.actuation_at_max_torque = inv.x_at_max;
  r.largest_solvable_actuation = inv.largest_solvable;
  r.curve = ReportedCurve(inv.points, layout);
  if (inv.reachable) {
    const CurvePoint& at = inv.at_x.point;
    if (tendon) {
      r.required_tension_n = inv.x;
      r.required_twist_deg = at.twist_deg;
    } else {
      r.required_twist_deg = inv.x;
    }
    r.normal_force_n = at.normal_force_n;
    r.normal_force_loss_pct = at.normal_force_loss_pct;
  }
  return r;
}

void BindCases(MissionCheckResult& result) {
  auto binding = [](const auto& cases, auto actuation) {
    int best = -1;
    for (size_t i = 0; i < cases.size(); ++i) {
      if (!cases[i].reachable) return static_cast<int>(i);
      if (best < 0 || actuation(cases[i]) > actuation(cases[best])) best = static_cast<int>(i);
    }
    return best;
  };
  result.binding_pitch_yaw =
      binding(result.pitch_yaw, [](const PitchYawResult& r) { return *r.required_tension_n; });
  result.binding_roll = binding(result.roll, [](const RollResult& r) {
    return r.required_tension_n ? *r.required_tension_n : *r.required_twist_deg;
  });
  bool pass = true;
  for (const auto& r : result.pitch_yaw) pass = pass && r.reachable;
  for (const auto& r : result.roll) pass = pass && r.reachable;
  result.pass = pass;
}

std::string MissionSummary(const MissionCheckSpec& spec, const MissionCheckResult& result) {
  std::ostringstream s;
  s.precision(4);
  s << spec.spacecraft << " " << (spec.control == Control::kAttitude ? "attitude" : "stabilization")
    << " (" << spec.requirements.name << ", " << spec.margin
    << "x): " << (result.pass ? "pass" : "fail");
  if (result.binding_pitch_yaw >= 0) {
    const auto& b = result.pitch_yaw[result.binding_pitch_yaw];
    s << "; pitch/yaw binds at " << b.name << " (" << b.requirement_source << ")";
    if (b.reachable) {
      s << ": " << *b.required_tension_n << " N, cable " << *b.cable_displacement_m * 1000
        << " mm, boom " << *b.boom_displacement_m << " m, thrust loss " << *b.normal_force_loss_pct
        << " %";
    } else {
      s << ": ";
      UnreachableNote(s, b, " up to " + Number(spec.max_tension_n) + " N");
    }
  }
  if (result.binding_roll >= 0) {
    const auto& b = result.roll[result.binding_roll];
    s << "; roll (" << RollMethodName(b.method) << ") binds at " << b.name << " ("
      << b.requirement_source << ")";
    if (b.reachable) {
      s << ": " << *b.required_twist_deg << " deg";
      if (b.required_tension_n) s << " at " << *b.required_tension_n << " N";
    } else {
      s << ": ";
      UnreachableNote(s, b, "");
    }
  }
  s << "; sail area used " << result.sail_area_used_m2 << " m^2 (L = " << spec.boom.length_m
    << " m)";
  return s.str();
}

}  // namespace cablessail::engine::mission::detail
