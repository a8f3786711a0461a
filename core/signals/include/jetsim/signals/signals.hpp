// Umbrella header of the signals module: plain value types crossing modules (architecture.md).
#pragma once

#include "jetsim/signals/actuator_command.hpp"
#include "jetsim/signals/contact_wrench.hpp"
#include "jetsim/signals/fault_event.hpp"
#include "jetsim/signals/plant_truth.hpp"
#include "jetsim/signals/rpm_map.hpp"
#include "jetsim/signals/sensor_readings.hpp"
