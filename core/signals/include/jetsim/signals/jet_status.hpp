// The detector's per-jet status codes, read by the session, the controller, the reference generator and the
// telemetry (docs/architecture.md "Jet statuses"). 0–2 are the paper's (spec §3); 3–5 come from fault
// isolation (detector.isolation).
#pragma once

#include <string_view>

namespace jetsim::signals {

enum class JetStatus : int {
  Healthy = 0,      ///< no fault
  Fault = 1,        ///< the paper's fault: the controller ramps the jet down (spec §4.8)
  Off = 2,          ///< the paper's off: faulty and reading 0 RPM
  SensorFault = 3,  ///< the RPM sensor failed, the turbine is healthy: flown as healthy, watched on its thrust
  Degraded = 4,     ///< partial loss: flown at its estimated capacity (effective T_max = capacity · T_max)
  Stuck = 5,        ///< the thrust no longer follows the command: a fixed-thrust jet, no longer commanded
};

/// A jet the controller has lost and ramps down (the paper's statuses 1 and 2): the post-fault schedule,
/// references and landing postures are for these.
constexpr bool jetLost(int status) {
  return status == 1 || status == 2;
}
/// A jet whose thrust the controller still commands (healthy, sensor fault, degraded): not lost, not stuck.
constexpr bool jetCommanded(int status) {
  return !jetLost(status) && status != 5;
}
/// A jet the controller flies differently from a healthy one (lost, degraded or stuck; not a sensor fault).
constexpr bool jetImpaired(int status) {
  return jetLost(status) || status == 4 || status == 5;
}
/// The status's name in the service's JSON and the recorded events: "healthy", "fault", "off", "sensor_fault",
/// "degraded", "stuck", else "unknown".
constexpr std::string_view jetStatusName(int status) {
  switch (status) {
    case 0:
      return "healthy";
    case 1:
      return "fault";
    case 2:
      return "off";
    case 3:
      return "sensor_fault";
    case 4:
      return "degraded";
    case 5:
      return "stuck";
  }
  return "unknown";
}

}  // namespace jetsim::signals
