// The one place where the built-in methods are registered: one line per method. Each method's
// descriptor (name, labels, paper row, options, caps, factory) sits beside its planner.
#include "spot/loop/method_registry.hpp"
#include "spot/process/process_method.hpp"
#include "spot/sogm/sogm_method.hpp"
#include "spot/spot/spot_method.hpp"
#include "spot/straight/straight_method.hpp"
#include "spot/super/super_method.hpp"

namespace spot::loop {

MethodRegistry BuiltinMethods() {
  MethodRegistry r;
  r.add(straight::StraightMethod());
  r.add(super::Super5Method());
  r.add(super::Super1Method());
  r.add(sogm::SogmMethod());
  r.add(SpotMethod());
  r.add(SpotNoBackupMethod());
  r.add(process::ProcessMethod());  // the base of every process-planner method (docs/process-protocol.md)
  return r;
}

}  // namespace spot::loop
