// The flight modes and their one transition table (docs/ground.md "Flight modes"): which QP runs and what the
// contact phase is told, from the ground estimate, the reference generator's landing and the pilot's buttons.
#pragma once

#include "jetsim/control/contact.hpp"
#include "jetsim/control/flight_controller.hpp"

namespace jetsim::control {

/// Standing on the ground (jets near idle or off), TakingOff (the take-off button held on the ground), Flying
/// (no foot in contact), Landing (the reference generator runs a landing, soles not yet carrying the robot),
/// Settling (after a landing's touchdown: the weight moves from the jets onto the legs).
enum class FlightMode { Standing, TakingOff, Flying, Landing, Settling };
const char* toString(FlightMode mode);

/// What the supervisor looks at each control step.
struct FlightModeInputs {
  bool ground = false;                          ///< the world has a ground (without it no contact phase starts)
  ContactPhase contact = ContactPhase::Flight;  ///< from the measured feet forces (GroundEstimator)
  double sole_clearance_m = 1e9;                ///< [m] height of the lowest sole above the ground
  bool landing = false;                         ///< the reference generator runs a landing
  bool takeoff = false;                         ///< the take-off button
};

struct FlightModeSettings {
  /// [m] landing: soles this close to the ground count as standing, so the contact QP can move the weight onto
  /// them (hovering on the ground the jets carry nearly all of it and the measured forces flicker)
  double touchdown_clearance_m = 0.005;
  /// [m] settling: a sole rocking up by less than this still counts as standing (the flight QP would spool the
  /// jets back up)
  double settle_clearance_m = 0.03;
};

class FlightModeSupervisor {
 public:
  explicit FlightModeSupervisor(const FlightModeSettings& settings = {}) : settings_(settings) {}
  /// One control step: the new mode, and in command() the contact fields it decides (both_feet, takeoff,
  /// settle, landing); the caller adds the reference generator's feet_level, landing posture and weights.
  FlightMode update(const FlightModeInputs& in);
  FlightMode mode() const { return mode_; }
  /// A landing's settle has begun (latched until the landing ends).
  bool settling() const { return settling_; }
  const ContactCommand& command() const { return command_; }
  ContactCommand& command() { return command_; }

 private:
  FlightModeSettings settings_;
  FlightMode mode_ = FlightMode::Flying;
  bool settling_ = false;
  ContactCommand command_;
};

}  // namespace jetsim::control
