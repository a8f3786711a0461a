// The joint servo works from readings only (architecture.md "Joint control"): a plant whose truth differs where
// the readings do not show it (true jet forces, masses, inertias, CoM) gets the same torques (to round-off); readings
// that differ give other torques. (The loop's rates: tests/sim/test_plant.cpp ServoRunsAt100HzInTheAirAnd1kHzOnTheGround.)
#include <gtest/gtest.h>

#include <vector>

#include "jetsim/dynamics/static_balance.hpp"
#include "jetsim/session/joint_servo_loop.hpp"
#include "jetsim/sim/plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

struct Rig {
  model::RobotModel plant_model;
  sim::Plant plant;
  session::JointServoLoop loop;
  Rig(const model::RobotModel& nominal, const sim::PlantSettings& s)
      : plant_model(s.perturbation.changesModel() ? sim::perturbedModel(nominal, s.perturbation) : nominal),
        plant(plant_model, s),
        loop(plant, nominal, control::JointServoSettings{}, s.world.gravity) {}
};

Configuration posture(const model::RobotModel& m, double z) {
  Configuration q = Configuration::zero(m.dofs());
  q.s = test::initialPosture(m);
  q.p_WB.z() = z;
  return q;
}

/// The first torque the servo sends after reset, for a plant with `s` at (q0, ν0) with thrusts T0.
Eigen::VectorXd firstTorque(const sim::PlantSettings& s, const Configuration& q0, const Velocity& nu0,
                            const Eigen::VectorXd& T0) {
  const model::RobotModel& m = test::defaultRobot();
  Rig r(m, s);
  r.plant.reset(q0, nu0, T0);
  r.loop.reset();
  return r.plant.jointTorques();
}

}  // namespace

TEST(JointServoLoop, TorquesComeFromTheReadingsNotFromThePlantsTruth) {
  const model::RobotModel& m = test::defaultRobot();
  const Configuration q0 = posture(m, 5.0);
  Velocity nu0 = Velocity::Zero(m.nv());
  nu0.segment<3>(3) = Vec3(0.2, -0.1, 0.3);  // a tumbling base: the bias forces matter
  for (int j = 0; j < m.dofs(); ++j) nu0[6 + j] = 0.1 * std::sin(0.5 + j);
  const Eigen::VectorXd T0 = dynamics::staticBalanceThrusts(m, q0);
  sim::PlantSettings nominal;
  nominal.world.ground = false;
  const Eigen::VectorXd tau = firstTorque(nominal, q0, nu0, T0);
  ASSERT_GT(tau.norm(), 1.0);  // the servo carries the arms' turbines against the jets' pull

  // the truth the readings do not show: jet forces other than the thrust sensors read, heavier bodies, a moved CoM
  sim::PlantSettings truth = nominal;
  truth.perturbation.jet_thrust_gain = Eigen::Vector4d(0.5, 1.0, 1.0, 1.4);
  truth.perturbation.mass_scale = 1.3;
  truth.perturbation.inertia_scale = 0.8;
  truth.perturbation.com_offset_m = Vec3(0.02, -0.01, 0.03);
  const Eigen::VectorXd tau_truth = firstTorque(truth, q0, nu0, T0);
  // the readings agree to round-off (Bullet keeps the base velocity at the base CoM, which the truth moved)
  EXPECT_LT((tau_truth - tau).norm(), 1e-9 * tau.norm());

  // counter-cases: what the readings show changes the torque
  sim::PlantSettings thrust_read = nominal;
  thrust_read.noise.thrust_N = 5.0;  // the thrust readings differ, the jets do not
  EXPECT_GT((firstTorque(thrust_read, q0, nu0, T0) - tau).norm(), 1e-3);
  sim::PlantSettings gyro = nominal;
  gyro.gyro_bias_radps = Vec3(0.5, -0.5, 0.5);  // the base reading differs, the base does not
  EXPECT_GT((firstTorque(gyro, q0, nu0, T0) - tau).norm(), 1e-3);
}

TEST(JointServoLoop, StandingTorquesComeFromTheFeetSensors) {
  // standing, the servo's feet are what the force/torque sensors read: with noise on those readings (the true
  // contact is the same at the first sample) the torques differ; the truth's masses do not change them
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantSettings s;
  Configuration q0 = posture(m, 0.62);
  auto torquesAfter = [&](const sim::PlantSettings& settings, int steps) {
    Rig r(m, settings);
    r.plant.reset(q0, Velocity::Zero(m.nv()), Eigen::VectorXd::Zero(4));
    r.loop.reset();
    signals::ActuatorCommand hold(m.dofs(), 4);
    std::vector<Eigen::VectorXd> out;
    for (int k = 0; k < steps; ++k) {
      r.loop.step(hold);
      out.push_back(r.plant.jointTorques());
    }
    return out;
  };
  const auto base = torquesAfter(s, 400);
  sim::PlantSettings noisy = s;
  noisy.noise.contact_force_N = 2.0;
  const auto with_noise = torquesAfter(noisy, 400);
  // the first steps fall onto the ground identically (no reading of a load yet); once a foot reads its load the
  // noisy sensors give other torques
  int first_difference = -1;
  for (int k = 0; k < 400 && first_difference < 0; ++k)
    if (base[static_cast<std::size_t>(k)] != with_noise[static_cast<std::size_t>(k)]) first_difference = k;
  ASSERT_GE(first_difference, 0) << "the feet readings never reached the torques";
  EXPECT_GT(first_difference, 0);
}
