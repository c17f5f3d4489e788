// The `straight` method's descriptor (spot/core/method_descriptor.hpp).
#pragma once

#include "spot/core/method_descriptor.hpp"

namespace spot::straight {

// `straight`: the minimum-jerk line to the goal, ignoring obstacles (the floor).
MethodDescriptor StraightMethod();

}  // namespace spot::straight
