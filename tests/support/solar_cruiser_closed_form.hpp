// Closed forms of this service's model that tests and benchmarks check against. Solar Cruiser's
// required cable tension at attitude control, margin 2, roll none scales as 1/r exactly in
// ccsub: 86.43860 N at a cable radius of 0.02 m (the transverse force included, so not thesis
// Table 2.7's 84.52 N), i.e. T = kScTensionTimesRadiusNm / r.
#pragma once

namespace cablessail::testing {

inline constexpr double kScCableRadiusM = 0.02;
inline constexpr double kScTensionAt2cmN = 86.43860;
inline constexpr double kScTensionTimesRadiusNm = kScCableRadiusM * kScTensionAt2cmN;  // N·m

}  // namespace cablessail::testing
