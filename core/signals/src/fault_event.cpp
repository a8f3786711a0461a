#include "jetsim/signals/fault_event.hpp"

#include <cmath>
#include <sstream>

#include "jetsim/common/error.hpp"

namespace jetsim::signals {

namespace {

constexpr const char* kWhere = "fault event";

std::string numberText(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

bool isDefined(FaultKind kind) {
  switch (kind) {
    case FaultKind::Shutdown:
    case FaultKind::Partial:
    case FaultKind::Stuck:
    case FaultKind::RpmSensor:
    case FaultKind::Clear:
      return true;
  }
  return false;
}

bool isDefined(RpmSensorMode mode) { return mode == RpmSensorMode::Freeze || mode == RpmSensorMode::Zero; }

}  // namespace

void FaultEvent::validate(int n_jets) const {
  if (!std::isfinite(t) || t < 0.0)
    throwInputError(kWhere, "field 't' = " + numberText(t) + " s: expected a finite time >= 0");
  if (jet < 0 || jet >= n_jets)
    throwInputError(kWhere, "field 'jet' = " + std::to_string(jet) + ": unknown jet index, expected 0.." +
                                std::to_string(n_jets - 1) + " (the robot has " + std::to_string(n_jets) +
                                " jets)");
  if (!isDefined(kind))
    throwInputError(kWhere, "field 'kind' = " + std::to_string(static_cast<int>(kind)) +
                                ": not a fault kind (shutdown, partial, stuck, rpm_sensor, clear)");
  if (kind == FaultKind::Partial && !(fraction > 0.0 && fraction < 1.0))
    throwInputError(kWhere, "field 'fraction' = " + numberText(fraction) +
                                ": a partial fault needs a fraction in the open interval (0, 1)");
  if (kind == FaultKind::RpmSensor && !isDefined(rpm_mode))
    throwInputError(kWhere, "field 'rpm_mode' = " + std::to_string(static_cast<int>(rpm_mode)) +
                                ": expected freeze or zero");
}

std::string_view toString(FaultKind kind) {
  switch (kind) {
    case FaultKind::Shutdown: return "shutdown";
    case FaultKind::Partial: return "partial";
    case FaultKind::Stuck: return "stuck";
    case FaultKind::RpmSensor: return "rpm_sensor";
    case FaultKind::Clear: return "clear";
  }
  return "invalid";
}

std::string_view toString(RpmSensorMode mode) {
  switch (mode) {
    case RpmSensorMode::Freeze: return "freeze";
    case RpmSensorMode::Zero: return "zero";
  }
  return "invalid";
}

FaultKind faultKindFromString(std::string_view name) {
  for (FaultKind k : {FaultKind::Shutdown, FaultKind::Partial, FaultKind::Stuck, FaultKind::RpmSensor,
                      FaultKind::Clear})
    if (name == toString(k)) return k;
  throwInputError("fault kind", "unknown name '" + std::string(name) +
                                    "', expected one of: shutdown, partial, stuck, rpm_sensor, clear");
}

RpmSensorMode rpmSensorModeFromString(std::string_view name) {
  for (RpmSensorMode m : {RpmSensorMode::Freeze, RpmSensorMode::Zero})
    if (name == toString(m)) return m;
  throwInputError("rpm sensor mode", "unknown name '" + std::string(name) + "', expected one of: freeze, zero");
}

std::string describe(const FaultEvent& e) {
  std::string text = "t=" + numberText(e.t) + " s jet " + std::to_string(e.jet) + " " + std::string(toString(e.kind));
  if (e.kind == FaultKind::Partial) text += " (fraction " + numberText(e.fraction) + ")";
  if (e.kind == FaultKind::RpmSensor) text += " (" + std::string(toString(e.rpm_mode)) + ")";
  return text;
}

}  // namespace jetsim::signals
