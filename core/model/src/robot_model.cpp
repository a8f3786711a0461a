#include "jetsim/model/robot_model.hpp"

#include "jetsim/common/error.hpp"

namespace jetsim::model {

namespace {
template <class T>
std::optional<int> findByName(const std::vector<T>& items, const std::string& name) {
  for (std::size_t i = 0; i < items.size(); ++i)
    if (items[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}
}  // namespace

double RobotModel::totalMass() const {
  double m = 0.0;
  for (const Body& b : bodies) m += b.inertia.mass;
  return m;
}

std::optional<int> RobotModel::frameIndex(const std::string& n) const {
  return findByName(frames, n);
}
std::optional<int> RobotModel::jointIndex(const std::string& n) const {
  return findByName(joints, n);
}
std::optional<int> RobotModel::bodyIndex(const std::string& n) const {
  return findByName(bodies, n);
}

int RobotModel::requireFrame(const std::string& n) const {
  if (auto i = frameIndex(n)) return *i;
  throwInputError(source, "no frame (link) named '" + n + "'");
}

}  // namespace jetsim::model
