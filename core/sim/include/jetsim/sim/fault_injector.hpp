// Fault injection into the plant (controller-spec §2.2, extended with the kinds of signals::FaultKind).
//
// Timing rule: applyDue(t_k) is called once per physics step, at the START of the step (before the turbines
// integrate it), with t_k the step's start time. An event with time t applies at the first physics step whose
// start time satisfies  t_k ≥ t − 1e-9  (the tolerance absorbs the rounding of t_k = k·dt). Example: dt = 1 ms,
// t = 0.0105 s → applies at step k = 11 (t_k = 0.011 s), not at k = 10; t = 0.015 s → k = 15. Note the paper's
// strict "t > 15 s" override starts one physics step later than an event at t = 15 s (at 15.001 s); schedule
// t = 15.001 to reproduce it exactly. Events due at the same step apply in time order, ties in scheduling order.
//
// Faults act on ground truth (TurbineBank) and on the RPM sensor; the detector only ever sees readings.
#pragma once

#include <cstddef>
#include <vector>

#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/plant_truth.hpp"
#include "jetsim/sim/rpm_sensor.hpp"
#include "jetsim/sim/turbine.hpp"

namespace jetsim::sim {

struct FaultInjectorSettings {
  double time_tolerance_s = 1e-9;  ///< [s] an event at t applies at the first step with t_k ≥ t − tolerance; ≥ 0

  /// Throws jetsim::InputError naming the field.
  void validate() const;
};

class FaultInjector {
 public:
  /// Keeps references: turbines and rpm must outlive the injector and have the same number of jets
  /// (InputError otherwise).
  FaultInjector(TurbineBank& turbines, RpmSensor& rpm, const FaultInjectorSettings& settings = {});

  /// Validates (FaultEvent::validate, InputError) and queues the event for applyDue. Allocates; call it
  /// outside the 1 kHz loop (scenario load, command queue).
  void schedule(const signals::FaultEvent& event);
  /// Validates and applies the event now, whatever its time.
  void applyNow(const signals::FaultEvent& event);
  /// Applies every queued event due at the physics step starting at t_step (see the timing rule above).
  /// Returns how many were applied. Allocates nothing.
  int applyDue(double t_step);

  std::size_t pending() const { return events_.size() - next_; }
  /// Queued events in application order; the first `applied()` of them have been applied.
  const std::vector<signals::FaultEvent>& timeline() const { return events_; }
  std::size_t applied() const { return next_; }
  /// Drops the events not yet applied (does not undo applied ones).
  void clearPending();

  /// Active fault of jet k, as in signals::PlantTruth::fault.
  signals::FaultKind activeFault(int jet) const;
  const FaultInjectorSettings& settings() const { return settings_; }

 private:
  void apply(const signals::FaultEvent& event);

  TurbineBank& turbines_;
  RpmSensor& rpm_;
  FaultInjectorSettings settings_;
  std::vector<signals::FaultEvent> events_;  // sorted by t (stable); [0, next_) applied
  std::size_t next_ = 0;
};

/// Fills the jets' ground truth from the turbines and the RPM sensor (everything in PlantTruth except t).
/// Resizes truth only when its sizes differ; allocation-free otherwise.
void fillPlantTruth(const TurbineBank& turbines, const RpmSensor& rpm, signals::PlantTruth& truth);

}  // namespace jetsim::sim
