// The descriptors of SUPER at 5 m/s (`super-5`) and at 1 m/s (`super-1`).
#pragma once

#include "spot/core/method_descriptor.hpp"

namespace spot::super {

MethodDescriptor Super5Method();
MethodDescriptor Super1Method();

}  // namespace spot::super
