// Factories of the built-in job kinds; each is registered by one line in all_kinds.cpp.
#pragma once

#include <memory>

#include "jobs/core/kind.hpp"

namespace cablessail::jobs {

std::unique_ptr<JobKind> MakePolyFitKind();
std::unique_ptr<JobKind> MakeBoomStaticsKind();
std::unique_ptr<JobKind> MakeTensionSweepKind();
std::unique_ptr<JobKind> MakeMotorRunKind();
std::unique_ptr<JobKind> MakeNnFkKind();
std::unique_ptr<JobKind> MakeFkPolyKind();
std::unique_ptr<JobKind> MakeAssumedModesKind();
std::unique_ptr<JobKind> MakePrototypeCompareKind();
std::unique_ptr<JobKind> MakeMissionCheckKind();
std::unique_ptr<JobKind> MakeDesignSearchKind();

}  // namespace cablessail::jobs
