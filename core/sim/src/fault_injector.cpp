#include "jetsim/sim/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "jetsim/common/error.hpp"

namespace jetsim::sim {

using signals::FaultEvent;
using signals::FaultKind;

void FaultInjectorSettings::validate() const {
  if (!std::isfinite(time_tolerance_s) || time_tolerance_s < 0.0) {
    std::ostringstream os;
    os << "field 'time_tolerance_s' = " << time_tolerance_s << ": expected a finite value >= 0";
    throwInputError("fault injector settings", os.str());
  }
}

FaultInjector::FaultInjector(TurbineBank& turbines, RpmSensor& rpm, const FaultInjectorSettings& settings)
    : turbines_(turbines), rpm_(rpm), settings_(settings) {
  settings_.validate();
  if (turbines_.size() != rpm_.size())
    throwInputError("fault injector", std::to_string(turbines_.size()) + " turbines but " +
                                          std::to_string(rpm_.size()) + " RPM sensor channels");
}

void FaultInjector::schedule(const FaultEvent& event) {
  event.validate(turbines_.size());
  const auto first_pending = events_.begin() + static_cast<std::ptrdiff_t>(next_);
  const auto at =
      std::upper_bound(first_pending, events_.end(), event.t, [](double t, const FaultEvent& e) { return t < e.t; });
  events_.insert(at, event);
}

void FaultInjector::applyNow(const FaultEvent& event) {
  event.validate(turbines_.size());
  apply(event);
}

int FaultInjector::applyDue(double t_step) {
  int count = 0;
  while (next_ < events_.size() && t_step >= events_[next_].t - settings_.time_tolerance_s) {
    apply(events_[next_]);
    ++next_;
    ++count;
  }
  return count;
}

void FaultInjector::clearPending() {
  events_.resize(next_);
}

void FaultInjector::apply(const FaultEvent& event) {
  switch (event.kind) {
    case FaultKind::Shutdown:
    case FaultKind::Stuck:
      turbines_.jet(event.jet).applyFault(event.kind);
      return;
    case FaultKind::Partial:
      turbines_.jet(event.jet).applyFault(event.kind, event.fraction);
      return;
    case FaultKind::RpmSensor:
      rpm_.setFault(event.jet, event.rpm_mode);
      return;
    case FaultKind::Clear:
      turbines_.jet(event.jet).applyFault(FaultKind::Clear);
      rpm_.clearFault(event.jet);
      return;
  }
}

FaultKind FaultInjector::activeFault(int jet) const {
  const FaultKind actuator = turbines_.jet(jet).fault();
  if (actuator != FaultKind::Clear) return actuator;
  return rpm_.faulty(jet) ? FaultKind::RpmSensor : FaultKind::Clear;
}

void fillPlantTruth(const TurbineBank& turbines, const RpmSensor& rpm, signals::PlantTruth& truth) {
  turbines.fillTruth(truth);  // sizes truth for the bank
  const int n = std::min(turbines.size(), rpm.size());
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    truth.rpm_true[k] = rpm.trueRpm(k, truth.thrust_N[k]);
    truth.rpm_sensor_fault[i] = rpm.faulty(k) ? 1 : 0;
    if (truth.fault[i] == FaultKind::Clear && rpm.faulty(k)) truth.fault[i] = FaultKind::RpmSensor;
  }
}

}  // namespace jetsim::sim
