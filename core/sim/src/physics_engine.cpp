// The engine-neutral part of physics_engine.hpp: the world settings' checks and the engine factory.
#include "jetsim/sim/physics_engine.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/sim/bullet_robot.hpp"
#include "jetsim/sim/mujoco_robot.hpp"

namespace jetsim::sim {

namespace {
std::string num(double x) {
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}
}  // namespace

const char* engineName(Engine engine) {
  return engine == Engine::Mujoco ? "mujoco" : "bullet";
}

void WorldSettings::validate() const {
  const std::string where = "WorldSettings";
  if (!std::isfinite(gravity) || gravity < 0.0)
    throwInputError(where + ".gravity", "must be a finite magnitude >= 0 m/s^2 (acts along -z), got " + num(gravity));
  if (!std::isfinite(dt) || dt <= 0.0 || dt > 0.1)
    throwInputError(where + ".dt", "must be a finite step in (0, 0.1] s, got " + num(dt));
  if (!std::isfinite(ground_friction) || ground_friction < 0.0)
    throwInputError(where + ".ground_friction", "must be a finite coefficient >= 0, got " + num(ground_friction));
  if (!std::isfinite(ground_restitution) || ground_restitution < 0.0 || ground_restitution > 1.0)
    throwInputError(where + ".ground_restitution", "must be in [0, 1], got " + num(ground_restitution));
  if (!std::isfinite(solver_residual_threshold) || solver_residual_threshold < 0.0)
    throwInputError(where + ".solver_residual_threshold",
                    "must be a finite squared residual >= 0, got " + num(solver_residual_threshold));
  if (solver_iterations < 1)
    throwInputError(where + ".solver_iterations", "must be >= 1, got " + std::to_string(solver_iterations));
}

std::unique_ptr<PhysicsEngine> makePhysicsEngine(const model::RobotModel& model, const WorldSettings& settings) {
  if (settings.engine == Engine::Mujoco) return std::make_unique<MujocoRobot>(model, settings);
  return std::make_unique<BulletRobot>(model, settings);
}

}  // namespace jetsim::sim
