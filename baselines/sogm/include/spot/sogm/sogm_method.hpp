// The descriptor of wu2024ICRA (`sogm`).
#pragma once

#include "spot/core/method_descriptor.hpp"

namespace spot::sogm {

MethodDescriptor SogmMethod();

}  // namespace spot::sogm
