#include "jetsim/model/robot_model.hpp"  // common may not include model
