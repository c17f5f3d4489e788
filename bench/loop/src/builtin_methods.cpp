// The one place where methods are registered. Adding a method = one `r.add(...)` line here (its
// option table may live next to it or in the method's own library).
#include "spot/loop/method_registry.hpp"
#include "spot/straight/straight_planner.hpp"

namespace spot::loop {

namespace {

MethodEntry StraightMethod() {
  using baselines::StraightOptions;
  OptionTable<StraightOptions> table;
  table.add("max_speed_mps", &StraightOptions::max_speed_mps, "top speed along the line [m/s], default 1.0")
      .add("period_s", &StraightOptions::period_s, "planning period [s], default 0.2");
  return MakeMethod("straight", std::move(table), StraightOptions{},
                    [](const StraightOptions& o, const scenario::ScenarioSpec&) {
                      return std::make_unique<baselines::StraightLinePlanner>(o);
                    });
}

}  // namespace

MethodRegistry BuiltinMethods() {
  MethodRegistry r;
  r.add(StraightMethod());
  return r;
}

}  // namespace spot::loop
