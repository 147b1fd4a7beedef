// Load evaluation: schedule / ramp / harmonic / constant semantics and breakpoints.
#include "geardyn/loads.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "geardyn/units.hpp"

namespace geardyn {
namespace {

constexpr double kTol = 1e-14;  // N·m: values are exact sums of the inputs

Model two_rotors() {
  Model m;
  m.rotors = {{"a", 1.0}, {"b", 1.0}};
  m.shafts = {{"s", 0, 1, 1.0, 0.0}};
  return m;
}

TEST(Loads, ScheduleIsRightContinuousZeroBeforeFirstAndHoldsLast) {
  Model m = two_rotors();
  TorqueLoad l;
  l.rotor = 0;
  l.schedule = {{1.0, 5.0}, {2.0, 0.0}, {4.0, 7.0}};
  m.torques = {l};
  const LoadSet s(m);
  EXPECT_NEAR(s.evaluate(0.5)[0], 0.0, kTol);
  EXPECT_NEAR(s.evaluate(1.0)[0], 5.0, kTol);  // at a breakpoint the new value applies
  EXPECT_NEAR(s.evaluate(1.999)[0], 5.0, kTol);
  EXPECT_NEAR(s.evaluate(2.0)[0], 0.0, kTol);
  EXPECT_NEAR(s.evaluate(4.0)[0], 7.0, kTol);
  EXPECT_NEAR(s.evaluate(100.0)[0], 7.0, kTol);
  EXPECT_NEAR(s.evaluate(3.0)[1], 0.0, kTol);
  const auto b = s.breakpoints(8.0);
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[0], 1.0);
  EXPECT_EQ(b[1], 2.0);
  EXPECT_EQ(b[2], 4.0);
  EXPECT_EQ(s.breakpoints(3.0).size(), 2u);  // only those inside (0, t_end)
}

TEST(Loads, ScheduleStartingAtZeroHasNoBreakpointThere) {
  Model m = two_rotors();
  TorqueLoad l;
  l.schedule = {{0.0, 75.0}, {2.0, 0.0}, {4.0, 75.0}};
  m.torques = {l};
  const LoadSet s(m);
  EXPECT_NEAR(s.evaluate(0.0)[0], 75.0, kTol);
  const auto b = s.breakpoints(8.0);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0], 2.0);
  EXPECT_EQ(b[1], 4.0);
}

TEST(Loads, RampInterpolatesWithSlopes) {
  Model m = two_rotors();
  TorqueLoad l;
  l.rotor = 1;
  l.ramp = {{1.0, 2.0}, {3.0, 6.0}};
  m.torques = {l};
  const LoadSet s(m);
  double v[2], sl[2];
  EXPECT_NEAR(s.evaluate(0.5)[1], 0.0, kTol);
  EXPECT_NEAR(s.evaluate(1.0)[1], 2.0, kTol);  // jump from 0 to the first value
  EXPECT_NEAR(s.evaluate(2.0)[1], 4.0, kTol);
  s.polynomial(2.0, v, sl);
  EXPECT_NEAR(v[1], 4.0, kTol);
  EXPECT_NEAR(sl[1], 2.0, kTol);
  s.polynomial(3.5, v, sl);
  EXPECT_NEAR(v[1], 6.0, kTol);
  EXPECT_NEAR(sl[1], 0.0, kTol);
  EXPECT_EQ(s.breakpoints(10.0).size(), 2u);
}

TEST(Loads, HarmonicAndConstantAndSumsAddUp) {
  Model m = two_rotors();
  TorqueLoad a;
  a.value = 3.0;
  a.amplitude = 2.0;
  a.frequency_hz = 5.0;
  a.phase = 0.25;
  TorqueLoad b;
  b.value = -1.0;
  m.torques = {a, b};
  const LoadSet s(m);
  const double t = 0.123;
  EXPECT_NEAR(s.evaluate(t)[0], 2.0 + 2.0 * std::sin(2 * kPi * 5.0 * t + 0.25), kTol);
  double du[2];
  s.derivative(t, du);
  EXPECT_NEAR(du[0], 2.0 * 2 * kPi * 5.0 * std::cos(2 * kPi * 5.0 * t + 0.25), 1e-12);
  EXPECT_TRUE(s.breakpoints(1.0).empty());
}

}  // namespace
}  // namespace geardyn
