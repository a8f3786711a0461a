// The flight modes' transition table (control/flight_modes.hpp) without physics: each row of the table as a
// sequence of inputs, and the contact command each mode hands the controller.
#include <gtest/gtest.h>

#include "jetsim/control/flight_modes.hpp"

using namespace jetsim;
using control::ContactPhase;
using control::FlightMode;
using control::FlightModeInputs;
using control::FlightModeSupervisor;

namespace {

FlightModeInputs onGround(ContactPhase contact, double clearance_m, bool landing = false, bool takeoff = false) {
  FlightModeInputs in;
  in.ground = true;
  in.contact = contact;
  in.sole_clearance_m = clearance_m;
  in.landing = landing;
  in.takeoff = takeoff;
  return in;
}

}  // namespace

TEST(FlightModeSupervisor, StandingTakesOffFliesAndLandsThroughSettling) {
  FlightModeSupervisor s;
  EXPECT_EQ(s.update(onGround(ContactPhase::BothFeet, 0.001)), FlightMode::Standing);
  EXPECT_TRUE(s.command().both_feet);
  EXPECT_FALSE(s.command().settle);
  EXPECT_EQ(s.update(onGround(ContactPhase::BothFeet, 0.001, false, true)), FlightMode::TakingOff);
  EXPECT_TRUE(s.command().takeoff);
  EXPECT_TRUE(s.command().both_feet);
  EXPECT_EQ(s.update(onGround(ContactPhase::OneFoot, 0.002, false, true)), FlightMode::TakingOff);
  EXPECT_FALSE(s.command().both_feet);  // one foot: the flight QP
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.5)), FlightMode::Flying);
  EXPECT_FALSE(s.command().both_feet);
  // a landing starts in the air
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.3, true)), FlightMode::Landing);
  EXPECT_TRUE(s.command().landing);
  EXPECT_FALSE(s.command().both_feet);
  EXPECT_FALSE(s.command().settle);
  // soles within the touchdown clearance count as standing before any force is measured, but settling waits
  // for a measured contact
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.004, true)), FlightMode::Landing);
  EXPECT_TRUE(s.command().both_feet);
  EXPECT_FALSE(s.command().settle);
  EXPECT_EQ(s.update(onGround(ContactPhase::OneFoot, 0.002, true)), FlightMode::Settling);
  EXPECT_TRUE(s.command().both_feet);
  EXPECT_TRUE(s.command().settle);
  EXPECT_TRUE(s.settling());
}

TEST(FlightModeSupervisor, SettlingHoldsWhileASoleRocksUpLessThanTheSettleClearance) {
  FlightModeSupervisor s;
  s.update(onGround(ContactPhase::BothFeet, 0.0, true));
  ASSERT_EQ(s.mode(), FlightMode::Settling);
  // rocking: no foot loaded, a sole 2 cm up (under 3 cm) — still standing and settling
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.02, true)), FlightMode::Settling);
  EXPECT_TRUE(s.command().both_feet);
  EXPECT_TRUE(s.command().settle);
  // 4 cm up: the contact QP stops (flight QP) but the settle stays latched
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.04, true)), FlightMode::Settling);
  EXPECT_FALSE(s.command().both_feet);
  EXPECT_FALSE(s.command().settle);
  EXPECT_TRUE(s.settling());
  // back within reach: the latched settle resumes without a measured contact
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.01, true)), FlightMode::Settling);
  EXPECT_TRUE(s.command().settle);
}

TEST(FlightModeSupervisor, TheLandingsEndClearsTheSettle) {
  FlightModeSupervisor s;
  s.update(onGround(ContactPhase::BothFeet, 0.0, true));
  ASSERT_TRUE(s.settling());
  EXPECT_EQ(s.update(onGround(ContactPhase::BothFeet, 0.0, false)), FlightMode::Standing);
  EXPECT_FALSE(s.settling());
  EXPECT_FALSE(s.command().settle);
  EXPECT_FALSE(s.command().landing);
  // without a measured contact and outside a landing, a low sole is not standing
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.001, false)), FlightMode::Flying);
  EXPECT_FALSE(s.command().both_feet);
}

TEST(FlightModeSupervisor, WithoutAGroundALandingNeverSettles) {
  FlightModeSupervisor s;
  FlightModeInputs in;  // no ground: the contact phase stays Flight
  in.landing = true;
  in.sole_clearance_m = 0.0;
  EXPECT_EQ(s.update(in), FlightMode::Landing);
  EXPECT_FALSE(s.command().both_feet);
  EXPECT_FALSE(s.command().settle);
  EXPECT_TRUE(s.command().landing);  // the legs still get their landing limits
}

TEST(FlightModeSupervisor, ClearancesComeFromTheSettings) {
  control::FlightModeSettings settings;
  settings.touchdown_clearance_m = 0.05;
  FlightModeSupervisor s(settings);
  EXPECT_EQ(s.update(onGround(ContactPhase::Flight, 0.04, true)), FlightMode::Landing);
  EXPECT_TRUE(s.command().both_feet);
  FlightModeSupervisor d;
  EXPECT_EQ(d.update(onGround(ContactPhase::Flight, 0.04, true)), FlightMode::Landing);
  EXPECT_FALSE(d.command().both_feet);
}

TEST(FlightModeSupervisor, NamesAreTheTelemetrysWords) {
  EXPECT_STREQ(control::toString(FlightMode::Standing), "standing");
  EXPECT_STREQ(control::toString(FlightMode::TakingOff), "taking_off");
  EXPECT_STREQ(control::toString(FlightMode::Flying), "flying");
  EXPECT_STREQ(control::toString(FlightMode::Landing), "landing");
  EXPECT_STREQ(control::toString(FlightMode::Settling), "settling");
}
