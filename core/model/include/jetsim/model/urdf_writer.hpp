// Writes a lumped RobotModel back as a URDF: one link per body (exact lumped inertia), the controlled
// joints as revolute joints, every named frame as a massless link on a fixed joint, and primitive
// geometry. Mesh visuals are replaced by primitives (bones between joints, turbine cylinders) so that the
// result draws without any mesh files.
#pragma once

#include <ostream>

#include "jetsim/model/robot_model.hpp"

namespace jetsim::model {

void writeLumpedUrdf(const RobotModel& model, std::ostream& out);

}  // namespace jetsim::model
