// The plant with the controller's joint servo closed around it, as the session runs them
// (session/joint_servo_loop.hpp): for tests and benchmarks that step the plant without a session.
#pragma once

#include "jetsim/control/joint_servo.hpp"
#include "jetsim/session/joint_servo_loop.hpp"
#include "jetsim/sim/plant.hpp"

namespace jetsim::test {

class ServoedPlant {
 public:
  /// `servo_model`: the controller's model the servo knows (default: the plant's `model`).
  ServoedPlant(const model::RobotModel& model, const sim::PlantSettings& settings,
               const control::JointServoSettings& servo = {}, const model::RobotModel* servo_model = nullptr)
      : plant_(model, settings),
        loop_(plant_, servo_model ? *servo_model : model, servo, settings.world.gravity),
        command_(model.dofs(), static_cast<int>(model.jets.size())) {}

  void reset(const Configuration& q, const Velocity& nu, const Eigen::VectorXd& T0_N) {
    plant_.reset(q, nu, T0_N);
    loop_.reset();
  }
  void apply(const signals::ActuatorCommand& command) {
    plant_.apply(command);
    command_ = command;
  }
  void step(int n = 1) { loop_.step(command_, n); }

  void schedule(const signals::FaultEvent& e) { plant_.schedule(e); }
  void applyNow(const signals::FaultEvent& e) { plant_.applyNow(e); }
  void sense(signals::SensorReadings& out) { plant_.sense(out); }
  const signals::PlantTruth& truth() { return plant_.truth(); }
  void state(Configuration& q, Velocity& nu) const { plant_.state(q, nu); }
  double time() const { return plant_.time(); }
  long stepCount() const { return plant_.stepCount(); }
  const sim::PlantSettings& settings() const { return plant_.settings(); }
  const model::RobotModel& model() const { return plant_.model(); }
  sim::PhysicsEngine& engine() { return plant_.engine(); }
  const sim::FaultInjector& faults() const { return plant_.faults(); }
  const Eigen::VectorXd& jointTorques() const { return plant_.jointTorques(); }
  int nonFootGroundContact() const { return plant_.nonFootGroundContact(); }
  const control::JointServo& servo() const { return loop_.servo(); }
  sim::Plant& plant() { return plant_; }

 private:
  sim::Plant plant_;
  session::JointServoLoop loop_;
  signals::ActuatorCommand command_;
};

}  // namespace jetsim::test
