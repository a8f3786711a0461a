#include "jetsim/control/flight_modes.hpp"

namespace jetsim::control {

const char* toString(FlightMode mode) {
  switch (mode) {
    case FlightMode::Standing:
      return "standing";
    case FlightMode::TakingOff:
      return "taking_off";
    case FlightMode::Flying:
      return "flying";
    case FlightMode::Landing:
      return "landing";
    case FlightMode::Settling:
      return "settling";
  }
  return "unknown";
}

FlightMode FlightModeSupervisor::update(const FlightModeInputs& in) {
  const bool landing_on_ground = in.ground && in.landing;
  const bool both_feet = in.contact == ContactPhase::BothFeet;
  const bool one_foot_or_more = in.contact != ContactPhase::Flight;
  if (!landing_on_ground) settling_ = false;
  command_.both_feet = both_feet || (landing_on_ground && in.sole_clearance_m < settings_.touchdown_clearance_m) ||
                       (settling_ && in.sole_clearance_m < settings_.settle_clearance_m);
  command_.takeoff = in.takeoff;
  command_.settle = landing_on_ground && command_.both_feet && (one_foot_or_more || settling_);
  if (command_.settle) settling_ = true;
  command_.landing = in.landing;
  if (settling_)
    mode_ = FlightMode::Settling;
  else if (in.landing)
    mode_ = FlightMode::Landing;
  else if (one_foot_or_more)
    mode_ = in.takeoff ? FlightMode::TakingOff : FlightMode::Standing;
  else
    mode_ = FlightMode::Flying;
  return mode_;
}

}  // namespace jetsim::control
