// The plant's departures from the controller's model (plant.hpp PlantPerturbation; docs/campaign.md
// "Robustness").
#include <cmath>
#include <string>

#include "jetsim/common/error.hpp"
#include "jetsim/sim/plant.hpp"

namespace jetsim::sim {

namespace {
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
}

bool PlantPerturbation::changesModel() const {
  if (mass_scale != 1.0 || inertia_scale != 1.0 || !com_offset_m.isZero(0.0)) return true;
  for (Eigen::Index k = 0; k < jet_axis_tilt_deg.size(); ++k)
    if (jet_axis_tilt_deg[k] != 0.0) return true;
  return false;
}

void PlantPerturbation::validate(int jets) const {
  const char* where = "plant";
  if (!(mass_scale > 0.0 && std::isfinite(mass_scale))) throwInputError("plant.mass_scale", "must be a finite number > 0");
  if (!(inertia_scale > 0.0 && std::isfinite(inertia_scale)))
    throwInputError("plant.inertia_scale", "must be a finite number > 0");
  if (!com_offset_m.allFinite()) throwInputError("plant.com_offset_m", "must be finite");
  for (const auto& [name, v] : {std::pair<const char*, const Eigen::VectorXd&>{"jet_thrust_gain", jet_thrust_gain},
                                {"jet_axis_tilt_deg", jet_axis_tilt_deg}}) {
    if (v.size() != 0 && v.size() != jets)
      throwInputError(std::string(where) + "." + name,
                      "expected one value per jet (" + std::to_string(jets) + "), got " + std::to_string(v.size()));
    if (!v.allFinite()) throwInputError(std::string(where) + "." + name, "values must be finite");
  }
}

model::RobotModel perturbedModel(const model::RobotModel& model, const PlantPerturbation& p) {
  model::RobotModel m = model;
  for (model::Body& b : m.bodies) {
    b.inertia.mass *= p.mass_scale;
    b.inertia.I_com *= p.mass_scale * p.inertia_scale;
  }
  if (!m.bodies.empty()) m.bodies[0].inertia.com += p.com_offset_m;  // the base body
  for (Eigen::Index k = 0; k < p.jet_axis_tilt_deg.size(); ++k) {
    model::Jet& jet = m.jets[static_cast<std::size_t>(k)];
    const Eigen::AngleAxisd tilt(p.jet_axis_tilt_deg[k] * kDegToRad, Vec3::UnitX());
    jet.axis_F = (tilt.toRotationMatrix() * jet.axis_F).normalized();
  }
  return m;
}

}  // namespace jetsim::sim
