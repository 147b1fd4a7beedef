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

// derivative() against a central difference of evaluate() away from breakpoints, and the
// right-continuous slope at them: a ramp's slope between its points, 0 before the first and after
// the last; a schedule contributes nothing.
TEST(Loads, DerivativeIsTheSlopeOfEvaluate) {
  Model m = two_rotors();
  TorqueLoad ramp, sched, harm;
  ramp.ramp = {{1.0, 2.0}, {3.0, 6.0}, {4.0, 0.0}};
  sched.rotor = 1;
  sched.schedule = {{0.5, 5.0}, {2.5, -1.0}};
  harm.rotor = 1;
  harm.amplitude = 0.5;
  harm.frequency_hz = 3.0;
  m.torques = {ramp, sched, harm};
  const LoadSet s(m);
  constexpr double h = 1e-6;
  for (double t : {0.3, 1.7, 2.2, 3.5, 4.6}) {
    double du[2];
    s.derivative(t, du);
    for (Eigen::Index i = 0; i < 2; ++i) {
      const double fd = (s.evaluate(t + h)[i] - s.evaluate(t - h)[i]) / (2 * h);
      EXPECT_NEAR(du[i], fd, 1e-6) << "t = " << t << ", rotor " << i;
    }
  }
  double du[2];
  s.derivative(1.0, du);  // at the ramp's first point: the slope that starts there
  EXPECT_DOUBLE_EQ(du[0], 2.0);
  s.derivative(3.0, du);
  EXPECT_DOUBLE_EQ(du[0], -6.0);
  s.derivative(4.0, du);  // the last point: held from here on
  EXPECT_DOUBLE_EQ(du[0], 0.0);
}

}  // namespace
}  // namespace geardyn
