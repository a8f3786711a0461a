// Module qp: problem description (problem.hpp), solution/status (result.hpp) and the Goldfarb–Idnani
// dual active-set solver (active_set_solver.hpp) for the QPs of controller-spec §4.6–§4.11.
#pragma once

#include "jetsim/qp/active_set_solver.hpp"
#include "jetsim/qp/problem.hpp"
#include "jetsim/qp/result.hpp"
