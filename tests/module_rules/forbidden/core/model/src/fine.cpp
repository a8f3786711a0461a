#include "jetsim/common/error.hpp"
