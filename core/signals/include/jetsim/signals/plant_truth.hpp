// Ground truth of the jets kept by the plant for telemetry and tests (never given to the detector or
// the controller): true thrust, the thrust-rate input the turbine actually acted on after fault injection
// (controller-spec §2.2 "sent_k"), and the active fault per jet.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "jetsim/signals/fault_event.hpp"

namespace jetsim::signals {

struct PlantTruth {
  double t = 0.0;                            ///< [s]
  Eigen::VectorXd thrust_N;                  ///< [N] true delivered thrust T_k
  Eigen::VectorXd thrust_dot_Nps;            ///< [N/s] true rate of change of T_k over the last physics step
  /// [N/s] the thrust-rate input the turbine model acted on during the last physics step, after fault
  /// injection: Ṫ*_k when healthy or Partial (the healthy turbine receives the command, its output is
  /// scaled), the shutdown override (−150 N/s) under Shutdown (for the engine model realised by cutting the
  /// throttle), 0 when Stuck (commands ignored), the engine's own Ṫ when driven open loop by a throttle.
  Eigen::VectorXd thrust_rate_applied_Nps;
  Eigen::VectorXd throttle;                  ///< engine throttle u ∈ [0, 120] (engine model; 0 for ideal)
  Eigen::VectorXd rpm_true;                  ///< [RPM] true turbine speed from the static map, unquantized
  /// Active fault per jet: the actuator fault (Shutdown, Partial, Stuck) when there is one, else RpmSensor
  /// when only the RPM sensor is faulty, else Clear (healthy).
  std::vector<FaultKind> fault;
  std::vector<std::uint8_t> rpm_sensor_fault;  ///< 1 when the jet's RPM reading is faulty (freeze/zero)

  PlantTruth() = default;
  explicit PlantTruth(int n_jets) { resize(n_jets); }
  /// Sizes and zeroes everything (fault = Clear). Copy-assigning between objects of the same size does not
  /// allocate.
  void resize(int n_jets);

  int nJets() const { return static_cast<int>(thrust_N.size()); }
};

}  // namespace jetsim::signals
