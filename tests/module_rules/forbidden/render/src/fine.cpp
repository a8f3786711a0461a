#include "jetsim/model/robot_model.hpp"
