// Per-jet turbine models of the plant (controller-spec §2):
//  * `ideal`  — §2.1, the model of the paper's simulations: a saturated integrator of the held thrust-rate
//               command, T ← clamp(T + u·dt, 0, T_max);
//  * `engine` — §2.3, the identified nonlinear second-order model T̈ = f(T,Ṫ) + g(T,Ṫ)·(u + B_UU u²) with
//               kerosene coefficients (arms: the "P100/P160" row, back: the "P220" row), integrated by the
//               simulator's second-order Taylor step, driven by the feedback-linearising throttle
//               controller that tracks the commanded thrust rate (K_P = 50, K_I = 0, u ∈ [0, 120]).
// Fault overlays (§2.2 shutdown and the scenario extensions partial/stuck) live here too; the FaultInjector
// decides when they start. Truth only: readings go through measureThrust() and the RpmSensor.
// Nothing here allocates after construction.
#pragma once

#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "jetsim/model/robot_model.hpp"
#include "jetsim/signals/engine_model.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/plant_truth.hpp"

namespace jetsim::sim {

enum class TurbineModel { Ideal, Engine };
/// "ideal", "engine".
std::string_view toString(TurbineModel model);
/// Inverse of toString; throws jetsim::InputError listing the accepted names.
TurbineModel turbineModelFromString(std::string_view name);

using signals::EngineCoefficients;  // the identified model lives in signals (engine_model.hpp)
/// The kerosene coefficient set of an engine class (arm: jets 1, 2; back: jets 3, 4).
EngineCoefficients engineCoefficients(model::EngineClass engine);

struct TurbineSettings {
  TurbineModel model = TurbineModel::Ideal;  ///< the paper's runs use `ideal` (§2.1, §8 item 10)
  /// engine: the thrust-rate tracker of §2.3 (K_P 50 1/s, K_I 0, throttle in [0, 120] units of the model)
  signals::ThrustRateTracker tracker{};
  double shutdown_rate_Nps = -150.0;         ///< [N/s] thrust-rate override of a shutdown fault (§2.2), < 0
  /// [N] engine, Shutdown only [ASSUMED]: with the throttle cut the engine follows its own dynamics until its
  /// thrust falls below this value; then it flames out and the thrust ramps to 0 at shutdown_rate_Nps. Needed
  /// because u = 0 in the identified model is idle, not a fuel cut (its u = 0 equilibrium is ≈15 N for the
  /// back engine; the arm engine creeps to 0 over ≈40 s). 0 disables the flame-out (pure model). ≥ 0.
  double engine_flameout_thrust_N = 20.0;

  /// Throws jetsim::InputError naming the field: gains finite and ≥ 0, 0 ≤ u_min < u_max finite,
  /// shutdown_rate_Nps finite and < 0, engine_flameout_thrust_N finite and ≥ 0.
  void validate() const;
};

/// One jet turbine: the healthy model (ideal or engine) plus the actuator-fault overlay.
///
/// Inputs are held between calls: setThrustRateCommand() (closed loop — the normal path; in `engine` mode the
/// throttle controller tracks it) or setThrottle() (open-loop engine, for identification/tests).
/// step(dt) advances one physics step.
class Turbine {
 public:
  /// Throws jetsim::InputError if the settings are invalid or T_max_N is not finite and > 0.
  Turbine(const TurbineSettings& settings, model::EngineClass engine, double T_max_N);

  /// Healthy, at rest: T = clamp(T0, 0, T_max), Ṫ = 0, command 0, closed loop, integrator 0.
  void reset(double T0_N = 0.0);

  /// Thrust-rate command Ṫ* [N/s], held until the next call. Selects closed-loop operation. A non-finite
  /// command is replaced by 0 and counted (nonFiniteCommands()).
  void setThrustRateCommand(double T_dot_cmd_Nps);
  /// Engine model only: open-loop throttle u (clamped to [u_min, u_max]), held until the next
  /// setThrustRateCommand(). Returns false (and does nothing) for the ideal model or a non-finite u.
  bool setThrottle(double u);

  /// One physics step of length dt [s] > 0 (a non-positive or non-finite dt does nothing).
  void step(double dt);

  /// Actuator faults: Shutdown, Partial (fraction in (0,1)), Stuck, Clear. RpmSensor is not an actuator fault
  /// and is ignored here. Takes effect immediately (the truth accessors reflect it before the next step):
  ///  * Shutdown: ideal — the command is overridden to shutdown_rate_Nps until T = 0 (then clamped);
  ///              engine — the throttle is cut to 0 and the engine spools down by its own dynamics, until
  ///              the thrust is below engine_flameout_thrust_N; from there it ramps to 0 at shutdown_rate_Nps.
  ///  * Partial:  delivered T = fraction × the thrust of the healthy model, which keeps following commands.
  ///              A new fraction on an already partial jet only changes the fraction.
  ///  * Stuck:    T and Ṫ frozen (Ṫ = 0) at the current value; commands ignored.
  ///  * Clear:    healthy again; the model restarts from the current true T (and true Ṫ for the engine).
  /// Entering any fault other than Partial→Partial restarts the healthy model from the current true state.
  void applyFault(signals::FaultKind kind, double fraction = 1.0);

  // ---- ground truth -----------------------------------------------------------------------------------
  double T() const { return T_; }          ///< [N] true delivered thrust
  double T_dot() const { return T_dot_; }  ///< [N/s] engine: state Ṫ (scaled if partial); ideal: ΔT/dt
  double T_max() const { return T_max_; }  ///< [N]
  double throttle() const { return u_; }   ///< engine throttle of the last step (0 for ideal)
  double thrustRateCommand() const { return T_dot_cmd_; }  ///< held Ṫ* [N/s]
  /// [N/s] thrust-rate input acted on in the last step after fault injection (see signals::PlantTruth):
  /// Ṫ* when healthy/partial, shutdown_rate_Nps under Shutdown, 0 when Stuck, the engine's Ṫ in open loop.
  double thrustRateApplied() const { return T_dot_applied_; }
  signals::FaultKind fault() const { return fault_; }  ///< Clear when healthy
  double faultFraction() const { return fraction_; }   ///< 1 unless Partial
  double healthyThrust() const { return h_.T; }        ///< [N] thrust of the internal healthy model
  bool openLoop() const { return open_loop_; }
  long nonFiniteCommands() const { return non_finite_commands_; }

  const TurbineSettings& settings() const { return settings_; }
  const EngineCoefficients& coefficients() const { return k_; }
  model::EngineClass engine() const { return engine_; }

 private:
  void stepIdeal(double dt);
  void stepEngine(double dt);
  void rebaseHealthy();                // healthy model ← current true state
  void updateDelivered();              // T, Ṫ from the healthy model and the fault

  TurbineSettings settings_;
  EngineCoefficients k_;
  model::EngineClass engine_;
  double T_max_;

  // healthy model state
  signals::EngineState h_;
  // held inputs
  double T_dot_cmd_ = 0.0, u_open_ = 0.0;
  bool open_loop_ = false;
  bool flameout_ = false;  // engine Shutdown: below engine_flameout_thrust_N, latched until the next fault event
  // fault overlay
  signals::FaultKind fault_ = signals::FaultKind::Clear;
  double fraction_ = 1.0;
  // outputs (truth)
  double T_ = 0.0, T_dot_ = 0.0, u_ = 0.0, T_dot_applied_ = 0.0;
  long non_finite_commands_ = 0;
};

/// The turbines of a robot, in RobotModel::jets order.
class TurbineBank {
 public:
  /// One turbine per jet (engine class and T_max from the jet). Throws jetsim::InputError on invalid settings
  /// or a jet without a positive max_thrust_N.
  TurbineBank(const TurbineSettings& settings, const std::vector<model::Jet>& jets);

  int size() const { return static_cast<int>(turbines_.size()); }
  Turbine& jet(int k) { return turbines_[static_cast<std::size_t>(k)]; }
  const Turbine& jet(int k) const { return turbines_[static_cast<std::size_t>(k)]; }
  const TurbineSettings& settings() const { return settings_; }

  /// All turbines healthy at rest with T = 0 (spec §2.1 initial/reset), or with the given thrusts.
  void reset();
  void reset(const Eigen::Ref<const Eigen::VectorXd>& T0_N);

  /// Held thrust-rate commands Ṫ* [N/s], one per jet (before fault injection — faults are applied inside).
  /// Throws std::invalid_argument on a size mismatch (a wiring bug, not an input error).
  void setThrustRateCommand(const Eigen::Ref<const Eigen::VectorXd>& T_dot_cmd_Nps);
  /// Advances every turbine by one physics step of dt [s].
  void step(double dt);

  /// The "measured thrust" the simulator publishes (spec §2.1: the thrust itself). Resizes out only when its
  /// size differs.
  void measureThrust(Eigen::VectorXd& thrust_N) const;
  /// Ground truth: true thrust per jet. Resizes out only when its size differs.
  void trueThrust(Eigen::VectorXd& T_N) const;
  /// Writes thrust_N, thrust_dot_Nps, thrust_rate_applied_Nps, throttle and the actuator part of `fault`
  /// (Shutdown/Partial/Stuck/Clear) into truth (resized only when its size differs). Leaves t, rpm_true and
  /// rpm_sensor_fault alone (see fillPlantTruth in fault_injector.hpp).
  void fillTruth(signals::PlantTruth& truth) const;

 private:
  TurbineSettings settings_;
  std::vector<Turbine> turbines_;
};

}  // namespace jetsim::sim
