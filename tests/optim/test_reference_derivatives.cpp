// Analytic derivatives of the reference generator's NLP against central finite differences (controller-spec
// §6.2–§6.3), at random points inside the bounds that satisfy the collision constraints, for every failure
// case; plus the manipulability matrix against the dynamics module's Λ_s and Ipopt's own derivative checker.
#include <gtest/gtest.h>

#include "optim_test_support.hpp"

using namespace jetsim;

namespace {

/// A random point inside the bounds (around x₀, within a fraction of each range) with every collision
/// constraint satisfied; falls back to x₀-nearby points after many tries.
Eigen::VectorXd randomFeasiblePoint(optim::ReferenceProblem& p, std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd g;
  for (int attempt = 0; attempt < 500; ++attempt) {
    Eigen::VectorXd x = p.x0();
    for (int i = 0; i < p.nx(); ++i) {
      const double half = 0.5 * (p.upper()[i] - p.lower()[i]);
      x[i] = std::clamp(x[i] + spread * half * u(rng), p.lower()[i], p.upper()[i]);
    }
    p.constraints(x, g);
    if ((g.segment(1, p.landingRowOffset() - 1).array() > 0.0).all()) return x;  // the collision rows
  }
  ADD_FAILURE() << "no collision-free random point found";
  return p.x0();
}

/// Central differences with a step relative to each variable's scale.
Eigen::VectorXd stepSizes(const optim::ReferenceProblem& p) {
  Eigen::VectorXd h = Eigen::VectorXd::Constant(p.nx(), 1e-6);
  h.tail(p.model().jets.size()).setConstant(1e-4);  // thrusts in N
  return h;
}

}  // namespace

// Also with the landing rows (sole normals, sole heights, CoM over the soles' centre, or over the point 0.9 c_L +
// 0.1 c_R for half the failure cases).
TEST(ReferenceDerivatives, ConstraintJacobianMatchesCentralDifferences) {
  const auto& in = test::defaultInputs();
  std::mt19937 rng(7);
  for (const bool landing : {false, true})
    for (const auto failed : test::failureCases(in.model)) {
      optim::ReferenceSettings settings;
      settings.landing = landing;
      if (failed && *failed % 2 == 0) settings.landing_com_sole_weights = Eigen::Vector2d(0.9, 0.1);
      auto p = test::makeProblem(in, failed, settings);
      if (landing) {
        EXPECT_EQ(p->ng(), p->landingRowOffset() + optim::ReferenceProblem::kLandingRows);
      }
      const Eigen::VectorXd h = stepSizes(*p);
      for (int trial = 0; trial < 3; ++trial) {
        const Eigen::VectorXd x = randomFeasiblePoint(*p, rng, 0.5);
        Eigen::MatrixXd J;
        p->constraintJacobian(x, J);
        Eigen::MatrixXd J_fd(p->ng(), p->nx());
        Eigen::VectorXd gp, gm;
        for (int c = 0; c < p->nx(); ++c) {
          Eigen::VectorXd xp = x, xm = x;
          xp[c] += h[c];
          xm[c] -= h[c];
          p->constraints(xp, gp);
          p->constraints(xm, gm);
          J_fd.col(c) = (gp - gm) / (2.0 * h[c]);
        }
        // Row-wise relative error; rows that are constant (spheres on one rigid body) must be zero.
        for (int r = 0; r < p->ng(); ++r) {
          const double scale = J_fd.row(r).cwiseAbs().maxCoeff();
          const double err = (J.row(r) - J_fd.row(r)).cwiseAbs().maxCoeff();
          if (scale < 1e-9) {
            EXPECT_LT(err, 1e-7) << test::caseName(in.model, failed) << " row " << r;
          } else {
            EXPECT_LT(err / scale, 1e-5) << test::caseName(in.model, failed) << " row " << r;
          }
        }
        // The declared sparsity covers every nonzero.
        Eigen::MatrixXd outside = J_fd;
        for (const auto& [r, c] : p->jacobianStructure()) outside(r, c) = 0.0;
        for (int r = 0; r < p->ng(); ++r)
          EXPECT_LT(outside.row(r).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, J_fd.row(r).cwiseAbs().maxCoeff()))
              << test::caseName(in.model, failed) << " row " << r;
        // A test that cannot pass trivially: the balance row and some collision rows move, and so do the
        // landing rows (a leg joint turns a sole, the CoM moves with every joint).
        EXPECT_GT(J_fd.row(0).norm(), 1.0);
        if (landing) {
          for (int r = p->landingRowOffset(); r < p->ng(); ++r)
            EXPECT_GT(J_fd.row(r).norm(), 1e-3) << test::caseName(in.model, failed) << " landing row " << r;
        }
      }
    }
}

TEST(ReferenceDerivatives, CostGradientMatchesCentralDifferences) {
  const auto& in = test::defaultInputs();
  std::mt19937 rng(11);
  for (const auto failed : test::failureCases(in.model)) {
    auto p = test::makeProblem(in, failed);
    const Eigen::VectorXd h = stepSizes(*p);
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd x = randomFeasiblePoint(*p, rng, 0.5);
      Eigen::VectorXd grad;
      p->objectiveGradient(x, grad);
      Eigen::VectorXd fd(p->nx());
      for (int c = 0; c < p->nx(); ++c) {
        Eigen::VectorXd xp = x, xm = x;
        xp[c] += h[c];
        xm[c] -= h[c];
        fd[c] = (p->objective(xp) - p->objective(xm)) / (2.0 * h[c]);
      }
      const double scale = fd.cwiseAbs().maxCoeff();
      ASSERT_GT(scale, 0.0);
      for (int c = 0; c < p->nx(); ++c)
        EXPECT_LT(std::abs(grad[c] - fd[c]) / scale, 1e-5)
            << test::caseName(in.model, failed) << " variable " << c << ": analytic " << grad[c] << " fd " << fd[c];
    }
  }
}

TEST(ReferenceDerivatives, ManipulabilityGradientWithoutRegularization) {
  // The manipulability term alone: joints and thrusts matter, base pose does not (invariance).
  const auto& in = test::defaultInputs();
  optim::ReferenceSettings s;
  s.regularization = 0.0;
  auto p = test::makeProblem(in, 1, s);
  std::mt19937 rng(3);
  const Eigen::VectorXd x = randomFeasiblePoint(*p, rng, 0.5);
  Eigen::VectorXd grad;
  p->objectiveGradient(x, grad);
  const Eigen::VectorXd h = stepSizes(*p);
  for (int c = 0; c < p->nx(); ++c) {
    Eigen::VectorXd xp = x, xm = x;
    xp[c] += h[c];
    xm[c] -= h[c];
    const double fd = (p->objective(xp) - p->objective(xm)) / (2.0 * h[c]);
    EXPECT_NEAR(grad[c], fd, 1e-5 * grad.cwiseAbs().maxCoeff()) << "variable " << c;
  }
  EXPECT_LT(grad.head<6>().cwiseAbs().maxCoeff(), 1e-9 * grad.cwiseAbs().maxCoeff());
  EXPECT_GT(grad.segment(optim::ReferenceProblem::kJoints, 11).cwiseAbs().maxCoeff(), 0.0);
}

TEST(ReferenceDerivatives, ManipulabilityMatrixEqualsTheDynamicsLambdaS) {
  // Independent implementation: C built here by first-order kinematics vs Λ_s of FloatingBaseDynamics.
  const auto& in = test::defaultInputs();
  auto p = test::makeProblem(in, std::nullopt);
  std::mt19937 rng(5);
  const Eigen::VectorXd x = randomFeasiblePoint(*p, rng, 0.8);
  dynamics::FloatingBaseDynamics dyn(in.model, 9.81);
  dyn.update(p->configuration(x), x.tail(in.model.jets.size()));
  const Eigen::MatrixXd C = p->manipulabilityMatrix(x);
  ASSERT_EQ(p->manipulabilityJoints().size(), 11u);  // torso and both arms
  for (std::size_t i = 0; i < p->manipulabilityJoints().size(); ++i) {
    EXPECT_EQ(p->manipulabilityJoints()[i], static_cast<int>(i));
    EXPECT_LT((C.col(i) - dyn.jetMapDerivative().col(6 + i)).norm(), 1e-9 * C.norm()) << "column " << i;
  }
  // And L̇ against A T − m g e3.
  Vec6 L_dot = dyn.jetMap() * x.tail(in.model.jets.size());
  L_dot[2] -= dyn.totalMass() * 9.81;
  EXPECT_LT((p->momentumRate(x) - L_dot).norm(), 1e-9);
}

TEST(ReferenceDerivatives, IpoptDerivativeCheckerFindsNoError) {
  // At x₀ (‖L̇‖ ≈ 120 N) Ipopt's forward differences (step 1e-8) carry ~1e-5 relative error on the balance
  // rows, hence 1e-4 here; the solved point is checked at 1e-5 in test_reference_solutions.cpp.
  const auto& in = test::defaultInputs();
  for (const std::optional<int> failed : {std::optional<int>{}, std::optional<int>{2}}) {
    auto p = test::makeProblem(in, failed);
    EXPECT_EQ(optim::ipoptDerivativeCheckErrors(*p, p->x0(), 1e-4), 0) << test::caseName(in.model, failed);
  }
}
