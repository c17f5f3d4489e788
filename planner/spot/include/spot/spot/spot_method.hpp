// The descriptors of SPOT (`spot`) and its ablation without the backup mode (`spot-nobackup`).
#pragma once

#include "spot/core/method_descriptor.hpp"

namespace spot {

// `spot`: SPOT as in the paper.
MethodDescriptor SpotMethod();
// `spot-nobackup`: the same planner with the backup mode off (the paper's ablation).
MethodDescriptor SpotNoBackupMethod();

}  // namespace spot
