// Fault events: plain values describing a turbine or RPM-sensor fault to be injected into the plant
// (controller-spec §2.2 for the paper's shutdown; the other kinds extend it for scenarios). The plant
// never reads scenario files: the scenario loader or the command protocol builds these values and the
// sim module's FaultInjector applies them.
#pragma once

#include <string>
#include <string_view>

namespace jetsim::signals {

/// What happens to a jet.
///  Shutdown  — complete loss as in the paper: the thrust-rate command is overridden to −150 N/s until 0 N.
///  Partial   — the jet delivers only `fraction` of the thrust the healthy turbine would deliver.
///  Stuck     — the thrust freezes at its current value; commands are ignored.
///  RpmSensor — the jet's RPM reading freezes or drops to 0 (`rpm_mode`); the thrust stays healthy.
///  Clear     — the jet is healthy again (thrust evolves from its current value; RPM reading live again).
enum class FaultKind { Shutdown, Partial, Stuck, RpmSensor, Clear };

/// How a faulty RPM sensor misbehaves.
enum class RpmSensorMode { Freeze, Zero };

/// One fault, to be applied at simulation time t to jet `jet`.
struct FaultEvent {
  double t = 0.0;                              ///< [s] simulation time, ≥ 0
  int jet = 0;                                 ///< 0-based jet index (spec's jet k is index k − 1)
  FaultKind kind = FaultKind::Shutdown;
  double fraction = 0.5;                       ///< Partial only: delivered share of the healthy thrust, in (0, 1)
  RpmSensorMode rpm_mode = RpmSensorMode::Freeze;  ///< RpmSensor only

  /// Throws jetsim::InputError naming the offending field when t is negative or not finite, jet is not in
  /// [0, n_jets), kind/rpm_mode hold an undefined value, or (Partial) fraction is not in the open interval (0, 1).
  void validate(int n_jets) const;
};

/// "shutdown", "partial", "stuck", "rpm_sensor", "clear".
std::string_view toString(FaultKind kind);
/// "freeze", "zero".
std::string_view toString(RpmSensorMode mode);
/// Inverse of toString; throws jetsim::InputError listing the accepted names for anything else
/// (exact, case-sensitive match).
FaultKind faultKindFromString(std::string_view name);
RpmSensorMode rpmSensorModeFromString(std::string_view name);

/// A one-line human-readable description, e.g. "t=15 s jet 1 partial (fraction 0.4)".
std::string describe(const FaultEvent& event);

}  // namespace jetsim::signals
