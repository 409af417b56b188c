#pragma once
// Constants the test files share (one definition, so the test executables can be unity builds).
namespace arbor::test {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

}  // namespace arbor::test
