// Internal to the mission check: its cases (see "Cases" in mission.hpp), one pitch/yaw or roll
// case from its curve to its result, the binding cases and the one-line summary.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/sail/mission.hpp"
#include "engine/sail/mission_curve.hpp"

namespace cablessail::engine::mission::detail {

// A pitch/yaw case of a requirement row: the sun's SIA and clock angle, the booms bent, the
// requirement and the set(s) it comes from.
struct PitchYawCase {
  std::string name;
  double sia_deg, clock_deg;
  std::vector<int> booms;
  double requirement;
  std::string from;
};

// The pitch/yaw cases of the requirement rows (sorted by SIA), as in mission.hpp.
std::vector<PitchYawCase> PitchYawCases(const MissionCheckSpec& spec,
                                        const std::vector<RequirementCase>& rows);

// One pitch/yaw case: the torque about the in-plane axis normal to boom 0 vs tension, inverted.
// `curve`: the case's memoised curve, or empty to sample it here (and leave it there for the
// memo). `tick` is called once per evaluation (progress; it may throw Cancelled).
PitchYawResult RunPitchYawCase(const MissionCheckSpec& spec, const PitchYawCase& c,
                               ShapeCache& bending, const std::vector<sail::SailElement>& flat,
                               const std::function<void()>& tick,
                               std::shared_ptr<const CurveSamples>& curve);

// One roll case: the torque about z vs twist (or vs tendon tension through `twisting`), inverted.
RollResult RunRollCase(const MissionCheckSpec& spec, const RequirementCase& row,
                       ShapeCache* twisting, const std::function<void()>& tick,
                       std::shared_ptr<const CurveSamples>& curve);

// The curves of the twist roll methods (simplified, trapezoid) of several rows at once, into
// `curves` (one per row): the sail at each grid twist is made once and loaded under every row's
// sun. The same curves, to the last bit, as RunRollCase samples one row at a time.
void SampleTwistRollCurves(const MissionCheckSpec& spec,
                           const std::vector<const RequirementCase*>& rows,
                           const std::function<void()>& tick,
                           const std::vector<std::shared_ptr<const CurveSamples>*>& curves);

// Binding cases (an unreachable case binds; else the largest required actuation) and pass/fail.
void BindCases(MissionCheckResult& result);

std::string MissionSummary(const MissionCheckSpec& spec, const MissionCheckResult& result);

}  // namespace cablessail::engine::mission::detail
