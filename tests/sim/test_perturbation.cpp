// The plant's departures from the controller's model (sim/plant.hpp PlantPerturbation): the perturbed model
// against the nominal one, and Newton's law for a robot released at the nominal hover thrusts with a thrust gain
// or a heavier body (a = g (1 − gain·m/m_plant)), the thrust sensor still reading the turbines' thrust, and the
// gyro bias on the reading.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/common/error.hpp"
#include "jetsim/dynamics/floating_base_dynamics.hpp"
#include "jetsim/dynamics/static_balance.hpp"
#include "jetsim/sim/plant.hpp"
#include "servoed_plant.hpp"
#include "test_support.hpp"

using namespace jetsim;

namespace {

/// The CoM height after `steps` physics steps of a robot released in hover at the nominal static-balance thrusts
/// with `perturbation`, commands zero (ideal turbines hold their thrust); the thrust reading at the end.
std::pair<double, Eigen::VectorXd> dropAfter(const sim::PlantPerturbation& perturbation, int steps, double& z0) {
  const model::RobotModel& m = test::defaultRobot();
  const model::RobotModel plant_model =
      perturbation.changesModel() ? sim::perturbedModel(m, perturbation) : model::RobotModel(m);
  sim::PlantSettings s;
  s.world.ground = false;
  s.perturbation = perturbation;
  Configuration q0 = Configuration::zero(m.dofs());
  q0.s = test::initialPosture(m);
  q0.p_WB = Vec3(0, 0, 5.0);
  const Eigen::VectorXd T0 = dynamics::staticBalanceThrusts(m, q0, s.world.gravity);
  test::ServoedPlant plant(plant_model, s, {}, &m);  // the servo knows the nominal model
  plant.reset(q0, Velocity::Zero(m.nv()), T0);
  signals::SensorReadings r(m.dofs(), static_cast<int>(m.jets.size()));
  dynamics::FloatingBaseDynamics kin(plant_model);
  plant.sense(r);
  kin.setConfiguration({r.p_WB, r.R_WB, r.s});
  z0 = kin.com().z();
  plant.step(steps);
  plant.sense(r);
  kin.setConfiguration({r.p_WB, r.R_WB, r.s});
  return {kin.com().z(), r.thrust_N};
}

}  // namespace

TEST(PlantPerturbation, ThePerturbedModelScalesMassMovesTheCoMAndTiltsTheNozzle) {
  const model::RobotModel& m = test::defaultRobot();
  sim::PlantPerturbation p;
  EXPECT_FALSE(p.changesModel());
  p.mass_scale = 1.2;
  p.inertia_scale = 1.5;
  p.com_offset_m = Vec3(0.01, -0.02, 0.0);
  p.jet_axis_tilt_deg = Eigen::Vector4d(0.0, 0.0, 3.0, 0.0);
  ASSERT_TRUE(p.changesModel());
  const model::RobotModel q = sim::perturbedModel(m, p);
  EXPECT_NEAR(q.totalMass(), 1.2 * m.totalMass(), 1e-9);
  EXPECT_LT((q.bodies[0].inertia.com - m.bodies[0].inertia.com - p.com_offset_m).norm(), 1e-15);
  EXPECT_LT((q.bodies[3].inertia.I_com - 1.8 * m.bodies[3].inertia.I_com).norm(), 1e-12);
  const double angle = std::acos(std::clamp(q.jets[2].axis_F.dot(m.jets[2].axis_F), -1.0, 1.0)) * 180.0 / M_PI;
  EXPECT_NEAR(angle, 3.0, 1e-9);
  EXPECT_EQ(q.jets[1].axis_F, m.jets[1].axis_F);
  EXPECT_EQ(q.jets[2].max_thrust_N, m.jets[2].max_thrust_N);
}

TEST(PlantPerturbation, ReleasedAtTheNominalHoverThrustsTheRobotFallsAsNewtonSays) {
  const double g = 9.81, t = 0.2;
  const int steps = 200;  // 1 ms each
  double z0 = 0.0;
  const auto [z_nominal, T_nominal] = dropAfter({}, steps, z0);
  EXPECT_NEAR(z_nominal, z0, 1e-4);  // hover
  sim::PlantPerturbation weak;
  weak.jet_thrust_gain = Eigen::Vector4d::Constant(0.9);
  const auto [z_weak, T_weak] = dropAfter(weak, steps, z0);
  EXPECT_NEAR(z_weak - z0, -0.5 * 0.1 * g * t * t, 2e-4);  // a = −0.1 g
  EXPECT_LT((T_weak - T_nominal).norm(), 1e-9);              // the sensor reads T, not gain · T
  sim::PlantPerturbation heavy;
  heavy.mass_scale = 1.25;
  const auto [z_heavy, T_heavy] = dropAfter(heavy, steps, z0);
  EXPECT_NEAR(z_heavy - z0, -0.5 * (1.0 - 1.0 / 1.25) * g * t * t, 2e-4);  // a = g (1 − m / m_plant)
}

TEST(PlantPerturbation, TheGyroBiasIsAddedToTheReading) {
  const model::RobotModel& m = test::defaultRobot();
  auto reading = [&](const Vec3& bias) {
    sim::PlantSettings s;
    s.world.ground = false;
    s.gyro_bias_radps = bias;
    sim::Plant plant(m, s);  // no servo: it reads the biased gyro, and the motion would differ
    Configuration q0 = Configuration::zero(m.dofs());
    q0.p_WB = Vec3(0, 0, 5.0);
    Velocity nu = Velocity::Zero(m.nv());
    nu.segment<3>(3) = Vec3(0.1, 0.2, -0.3);
    plant.reset(q0, nu, Eigen::VectorXd::Zero(4));
    plant.step(3);
    signals::SensorReadings r(m.dofs(), 4);
    plant.sense(r);
    return r.omega_WB;
  };
  const Vec3 bias(0.01, -0.02, 0.03);
  EXPECT_LT((reading(bias) - reading(Vec3::Zero()) - bias).norm(), 1e-15);
}

TEST(PlantPerturbation, PerJetValuesNeedOnePerJet) {
  sim::PlantPerturbation p;
  p.jet_thrust_gain = Eigen::Vector2d(1.0, 1.0);
  EXPECT_THROW(p.validate(4), InputError);
  p.jet_thrust_gain = Eigen::Vector4d::Ones();
  EXPECT_NO_THROW(p.validate(4));
  p.mass_scale = 0.0;
  EXPECT_THROW(p.validate(4), InputError);
}
