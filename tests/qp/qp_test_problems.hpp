// Random strictly convex QPs and flight-like QP sequences (controller-spec §4.6–§4.7) for the qp tests and
// the QP benchmark.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "jetsim/qp/problem.hpp"

namespace jetsim::qp::test_problems {

enum class Shape { Box, BoxFar, Rows, RowsFar };
Eigen::MatrixXd randomSpdMatrix(std::mt19937& rng, int n);
Problem randomProblem(std::mt19937& rng, int n, int m, Shape shape, Eigen::VectorXd* feasible_point = nullptr);
std::vector<Problem> flightLikeSequence(unsigned seed, int length, double demand = 120.0);
std::vector<Problem> perturbedSequence(unsigned seed, int n, int m, int length, double relative);

}  // namespace jetsim::qp::test_problems
