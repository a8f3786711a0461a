// The ground estimate from readings alone (control/ground_estimator.hpp) against an independent kinematics
// pass: soles, clearance, CoM offsets, tilt; the base attitude that lays the soles flat; the contact phase from
// the feet forces.
#include <gtest/gtest.h>

#include <cmath>

#include "jetsim/control/ground_estimator.hpp"
#include "test_support.hpp"

using namespace jetsim;
using control::ContactPhase;
using control::GroundEstimator;

namespace {

struct Fixture {
  const model::RobotModel& m = test::defaultRobot();
  int soles[2] = {*m.frameIndex("l_sole"), *m.frameIndex("r_sole")};
  Vec3 c_S = Vec3(0.02, -0.01, 0.0);
  GroundEstimator estimator{m, soles, c_S};
  signals::SensorReadings r{m.dofs(), static_cast<int>(m.jets.size())};

  Configuration configuration(const Vec3& rpy, const Vec3& p) {
    Configuration q = Configuration::zero(m.dofs());
    for (int j = 0; j < m.dofs(); ++j) q.s[j] = 0.05 * std::sin(1.0 + j);
    q.R_WB = rotationFromRpy(rpy);
    q.p_WB = p;
    r.p_WB = q.p_WB;
    r.R_WB = q.R_WB;
    r.s = q.s;
    return q;
  }
};

}  // namespace

TEST(GroundEstimator, SolesClearanceAndComOffsetsMatchAnIndependentKinematicsPass) {
  Fixture f;
  const Configuration q = f.configuration(Vec3(0.1, -0.05, 0.4), Vec3(0.3, -0.2, 0.9));
  f.estimator.reset(q, false);
  const control::GroundEstimate& e = f.estimator.update(f.r);
  dynamics::FloatingBaseDynamics kin(f.m);
  kin.setConfiguration(q);
  const SE3 X_L = kin.framePose(f.soles[0]), X_R = kin.framePose(f.soles[1]);
  EXPECT_NEAR(e.input.clearance_m, std::min(X_L.p.z(), X_R.p.z()), 1e-12);
  EXPECT_LT((e.input.com - kin.com()).norm(), 1e-12);
  for (int i = 0; i < 2; ++i) {
    const SE3& X = i == 0 ? X_L : X_R;
    EXPECT_LT((e.X_sole[i].p - X.p).norm(), 1e-12);
    const Vec3 c = X.p + X.R * f.c_S;
    EXPECT_NEAR(e.com_sole_offset_m[2 * i], kin.com().x() - c.x(), 1e-12);
    EXPECT_NEAR(e.com_sole_offset_m[2 * i + 1], kin.com().y() - c.y(), 1e-12);
    EXPECT_NEAR(e.sole_tilt_deg[i], std::acos(X.R(2, 2)) * 180.0 / M_PI, 1e-9);
  }
  EXPECT_LT((e.input.rpy - Vec3(0.1, -0.05, 0.4)).norm(), 1e-12);
}

TEST(GroundEstimator, TheLevelAttitudeLaysTheSolesFlat) {
  Fixture f;
  f.configuration(Vec3(0.2, 0.15, -0.7), Vec3(0.0, 0.0, 1.0));
  const control::GroundEstimate& e = f.estimator.update(f.r);
  ASSERT_TRUE(std::isfinite(e.input.level_roll) && std::isfinite(e.input.level_pitch));
  // the robot at the level roll and pitch (any yaw keeps the vertical vertical): mean sole normal along e_z
  const Configuration q = f.configuration(Vec3(e.input.level_roll, e.input.level_pitch, 0.0), Vec3::Zero());
  dynamics::FloatingBaseDynamics kin(f.m);
  kin.setConfiguration(q);
  const Vec3 n = (kin.framePose(f.soles[0]).R.col(2) + kin.framePose(f.soles[1]).R.col(2)).normalized();
  EXPECT_LT((n - Vec3::UnitZ()).norm(), 1e-9);
}

TEST(GroundEstimator, ContactPhaseFromTheMeasuredFeetForces) {
  Fixture f;
  const Configuration q = f.configuration(Vec3::Zero(), Vec3(0.0, 0.0, 0.6));
  f.estimator.reset(q, true);
  EXPECT_EQ(f.estimator.contact().phase(), ContactPhase::BothFeet);  // placed standing
  f.r.wrench_feet_W[signals::kLeftFoot][2] = 3.0;                    // under the 3.5 N threshold
  f.r.wrench_feet_W[signals::kRightFoot][2] = 0.0;
  EXPECT_EQ(f.estimator.update(f.r).phase, ContactPhase::Flight);
  EXPECT_FALSE(f.estimator.estimate().input.in_contact);
  f.r.wrench_feet_W[signals::kRightFoot][2] = 40.0;
  EXPECT_EQ(f.estimator.update(f.r).phase, ContactPhase::OneFoot);
  EXPECT_TRUE(f.estimator.estimate().input.in_contact);
  EXPECT_TRUE(f.estimator.contact().landed());  // contact back after a flight
  f.r.wrench_feet_W[signals::kLeftFoot][2] = 40.0;
  EXPECT_EQ(f.estimator.update(f.r).phase, ContactPhase::BothFeet);
}
