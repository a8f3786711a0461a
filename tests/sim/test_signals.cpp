// signals: FaultEvent validation and names, sizing of the value types (signals/*.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/signals/signals.hpp"

using namespace jetsim;
using namespace jetsim::signals;

namespace {

// Runs f, expects an InputError whose message contains every fragment.
template <class F>
void expectInputError(F&& f, std::initializer_list<const char*> fragments) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string what = e.what();
    for (const char* fragment : fragments)
      EXPECT_NE(what.find(fragment), std::string::npos) << "message '" << what << "' lacks '" << fragment << "'";
  }
}

FaultEvent event(double t, int jet, FaultKind kind, double fraction = 0.5) {
  FaultEvent e;
  e.t = t;
  e.jet = jet;
  e.kind = kind;
  e.fraction = fraction;
  return e;
}

}  // namespace

TEST(SignalsFaultEvent, ValidEventsPass) {
  EXPECT_NO_THROW(event(15.0, 1, FaultKind::Shutdown).validate(4));
  EXPECT_NO_THROW(event(0.0, 0, FaultKind::Partial, 0.01).validate(4));
  EXPECT_NO_THROW(event(3.0, 3, FaultKind::Partial, 0.99).validate(4));
  EXPECT_NO_THROW(event(3.0, 2, FaultKind::Stuck).validate(4));
  EXPECT_NO_THROW(event(3.0, 2, FaultKind::RpmSensor).validate(4));
  EXPECT_NO_THROW(event(3.0, 2, FaultKind::Clear).validate(4));
  // the fraction only matters for partial faults
  EXPECT_NO_THROW(event(3.0, 2, FaultKind::Shutdown, 7.0).validate(4));
}

TEST(SignalsFaultEvent, UnknownJetIndexThrows) {
  expectInputError([] { event(1.0, 4, FaultKind::Shutdown).validate(4); }, {"jet", "4", "0..3"});
  expectInputError([] { event(1.0, -1, FaultKind::Stuck).validate(4); }, {"jet", "-1"});
  expectInputError([] { event(1.0, 0, FaultKind::Clear).validate(0); }, {"jet"});
}

TEST(SignalsFaultEvent, FractionOutsideOpenUnitIntervalThrows) {
  for (double f : {0.0, 1.0, -0.2, 1.5, std::nan("")})
    expectInputError([f] { event(1.0, 0, FaultKind::Partial, f).validate(4); }, {"fraction", "(0, 1)"});
}

TEST(SignalsFaultEvent, NegativeOrNonFiniteTimeThrows) {
  expectInputError([] { event(-0.001, 0, FaultKind::Shutdown).validate(4); }, {"'t'", "-0.001", ">= 0"});
  expectInputError([] { event(std::nan(""), 0, FaultKind::Shutdown).validate(4); }, {"'t'"});
  expectInputError([] { event(std::numeric_limits<double>::infinity(), 0, FaultKind::Shutdown).validate(4); }, {"'t'"});
}

TEST(SignalsFaultEvent, UndefinedEnumValuesThrow) {
  expectInputError([] { event(1.0, 0, static_cast<FaultKind>(42)).validate(4); }, {"kind", "42"});
  FaultEvent e = event(1.0, 0, FaultKind::RpmSensor);
  e.rpm_mode = static_cast<RpmSensorMode>(9);
  expectInputError([&] { e.validate(4); }, {"rpm_mode"});
}

TEST(SignalsFaultKind, NamesRoundTrip) {
  const std::pair<FaultKind, const char*> table[] = {{FaultKind::Shutdown, "shutdown"},
                                                     {FaultKind::Partial, "partial"},
                                                     {FaultKind::Stuck, "stuck"},
                                                     {FaultKind::RpmSensor, "rpm_sensor"},
                                                     {FaultKind::Clear, "clear"}};
  for (const auto& [kind, name] : table) {
    EXPECT_EQ(toString(kind), name);
    EXPECT_EQ(faultKindFromString(name), kind);
  }
  EXPECT_EQ(toString(RpmSensorMode::Freeze), "freeze");
  EXPECT_EQ(toString(RpmSensorMode::Zero), "zero");
  EXPECT_EQ(rpmSensorModeFromString("freeze"), RpmSensorMode::Freeze);
  EXPECT_EQ(rpmSensorModeFromString("zero"), RpmSensorMode::Zero);
}

TEST(SignalsFaultKind, UnknownNamesThrowWithTheAcceptedList) {
  expectInputError([] { faultKindFromString("explode"); }, {"'explode'", "shutdown", "rpm_sensor", "clear"});
  expectInputError([] { faultKindFromString("Shutdown"); }, {"'Shutdown'"});  // case-sensitive
  expectInputError([] { faultKindFromString(""); }, {"''"});
  expectInputError([] { rpmSensorModeFromString("melt"); }, {"'melt'", "freeze", "zero"});
}

TEST(SignalsFaultEvent, DescribeNamesKindAndParameters) {
  FaultEvent e = event(15.0, 1, FaultKind::Partial, 0.25);
  EXPECT_EQ(describe(e), "t=15 s jet 1 partial (fraction 0.25)");
  e.kind = FaultKind::RpmSensor;
  e.rpm_mode = RpmSensorMode::Zero;
  EXPECT_EQ(describe(e), "t=15 s jet 1 rpm_sensor (zero)");
}

TEST(SignalsValueTypes, ResizeSizesAndZeroes) {
  SensorReadings r(23, 4);
  EXPECT_EQ(r.nJoints(), 23);
  EXPECT_EQ(r.nJets(), 4);
  EXPECT_EQ(r.s_dot.size(), 23);
  EXPECT_EQ(r.rpm.size(), 4);
  EXPECT_TRUE(r.R_WB.isIdentity());
  EXPECT_EQ(r.s.squaredNorm() + r.thrust_N.squaredNorm() + r.wrench_feet_W[kRightFoot].squaredNorm(), 0.0);
  r.rpm[2] = 5.0;
  r.wrench_feet_W[kLeftFoot][2] = 300.0;
  r.resize(3, 2);
  EXPECT_EQ(r.nJoints(), 3);
  EXPECT_EQ(r.nJets(), 2);
  EXPECT_EQ(r.wrench_feet_W[kLeftFoot][2], 0.0);

  ActuatorCommand c(23, 4);
  EXPECT_EQ(c.nJoints(), 23);
  EXPECT_EQ(c.nJets(), 4);
  EXPECT_EQ(c.thrust_rate_Nps.squaredNorm() + c.joint_velocity.squaredNorm(), 0.0);

  PlantTruth p(4);
  EXPECT_EQ(p.nJets(), 4);
  ASSERT_EQ(p.fault.size(), 4u);
  for (FaultKind k : p.fault) EXPECT_EQ(k, FaultKind::Clear);
  EXPECT_EQ(p.rpm_sensor_fault.size(), 4u);
  EXPECT_EQ(p.rpm_true.size(), 4);
}

TEST(SignalsValueTypes, CopyAssignmentCopiesEverything) {
  SensorReadings a(2, 3), b(2, 3);
  a.t = 1.5;
  a.p_WB = Vec3(1, 2, 3);
  a.s << 0.1, 0.2;
  a.rpm << 100, 200, 300;
  a.wrench_feet_W[kRightFoot][5] = -4.0;
  const double* data_before = b.rpm.data();
  b = a;
  EXPECT_EQ(b.rpm.data(), data_before);  // same storage reused
  EXPECT_EQ(b.t, 1.5);
  EXPECT_EQ(b.p_WB, a.p_WB);
  EXPECT_EQ(b.s, a.s);
  EXPECT_EQ(b.rpm, a.rpm);
  EXPECT_EQ(b.wrench_feet_W[kRightFoot][5], -4.0);
}
