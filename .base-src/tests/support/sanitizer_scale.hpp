// Sanitizer builds (CABLESSAIL_SANITIZE) run the engine 5-20x slower. Tests that need a job to be
// still running when they act, or that wait for work to end, scale by these: the work down, so
// a test does the same thing in the same time, and the deadlines up, for a loaded machine.
#pragma once

namespace cablessail::testing {

#ifdef CABLESSAIL_SANITIZED
inline constexpr int kWorkDivisor = 10;
inline constexpr int kDeadlineFactor = 3;
#else
inline constexpr int kWorkDivisor = 1;
inline constexpr int kDeadlineFactor = 1;
#endif

}  // namespace cablessail::testing
