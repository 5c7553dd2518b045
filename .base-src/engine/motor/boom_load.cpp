#include "engine/motor/boom_load.hpp"

#include <algorithm>
#include <sstream>

#include "engine/boom/sweep.hpp"

namespace cablessail::engine::motor {

BoomLoad LoadFromBoomStatics(const BoomLoadSpec& spec) {
  BoomLoad out;
  auto tensions = spec.tensions_n;
  std::sort(tensions.begin(), tensions.end());
  boom::StaticsLoad load;
  load.tendons.push_back({});  // one direct tendon at 0 deg
  bool all_converged = true;
  boom::SweepTension(spec.boom, load, 0, tensions, spec.model, {},
                     [&](std::size_t i, const boom::StaticsResult& r) {
                       if (!r.verdict.converged) {
                         std::ostringstream m;
                         m << "the boom load sweep did not converge at " << tensions[i]
                           << " N: " << r.verdict.message;
                         out.verdict = {false, r.verdict.iterations, r.verdict.residual, m.str()};
                         all_converged = false;
                         return false;
                       }
                       out.sweep.cable_change_m.push_back(r.tendon_displacement_m[0]);
                       out.sweep.tension_n.push_back(tensions[i]);
                       out.sweep.tip_deflection_m.push_back(r.tip_deflection_m);
                       return true;
                     });
  if (!all_converged) return out;
  auto fit =
      FitLoadFromBoomSweep(out.sweep, spec.winch_radius_m, spec.order, spec.cable_stretch_ratio);
  if (!fit.verdict.converged) {
    out.verdict = {false, 0, 0, "the load fit failed: " + fit.verdict.message};
    return out;
  }
  out.verdict = {true, static_cast<int>(tensions.size()), 0,
                 std::to_string(tensions.size()) + " statics solves converged; load fitted"};
  out.fit = std::move(fit);
  return out;
}

MotorJobResult RunMotorWithLoad(const MotorRunSpec& spec,
                                const std::optional<BoomLoadSpec>& boom_load,
                                const ProgressCallback& progress, FieldErrors* errors) {
  MotorJobResult out;
  MotorRunSpec run = spec;
  if (boom_load) {
    auto load = LoadFromBoomStatics(*boom_load);
    if (!load.verdict.converged) {
      out.load_verdict = load.verdict;
      out.load = run.load;
      return out;
    }
    out.load_fit = std::move(load.fit);
    run.load = out.load_fit->load;
    out.load_verdict = load.verdict;
  }
  out.load = run.load;
  out.run = RunMotor(run, progress, errors);
  return out;
}

}  // namespace cablessail::engine::motor
