// Tiny plugins for the plugin tests (check_bad_plugins.py), one per defect, chosen at compile time
// by SPOT_TEST_PLUGIN: each builds as its own shared library.
#include <cmath>
#include <csignal>
#include <limits>
#include <memory>
#include <stdexcept>

#include "spot/core/plugin.hpp"

namespace {

// What the faulty planner does at its first plan() call.
enum class Fault { kThrow, kNan, kSegv, kHang, kEscape };

struct NoOptions {};

class FaultyPlanner final : public spot::Planner {
 public:
  explicit FaultyPlanner(Fault f) : fault_(f) {}
  std::string_view name() const override { return "fault"; }
  double period_s() const override { return 0.1; }
  void reset(std::uint64_t /*seed*/) override { escaped_ = false; }
  spot::PlanResult plan(const spot::PlanRequest& req) override {
    spot::PlanResult r;
    if (escaped_) {
      r.status = spot::PlanStatus::kKeepTrajectory;
      return r;
    }
    switch (fault_) {
      case Fault::kThrow:
        throw std::runtime_error("fault-throw: thrown on purpose");
      case Fault::kNan: {
        spot::State a = req.start, b = req.start;
        b.p.x() = std::numeric_limits<double>::quiet_NaN();
        b.t_s = a.t_s + 1.0;
        r.trajectory = spot::PiecewisePolynomial::QuinticBetween(a, b);
        r.status = spot::PlanStatus::kNewTrajectory;
        return r;
      }
      case Fault::kSegv:
        std::raise(SIGSEGV);
        return r;
      case Fault::kEscape: {  // sideways, 30 m off the start: out of the arena's x-y box
        spot::State a = req.start, b;
        a.v.setZero();
        a.a.setZero();
        b.p = a.p + spot::Vec3(0.0, 30.0, 0.0);
        b.t_s = a.t_s + 30.0;
        r.trajectory = spot::PiecewisePolynomial::QuinticBetween(a, b);
        r.status = spot::PlanStatus::kNewTrajectory;
        escaped_ = true;
        return r;
      }
      case Fault::kHang:
        for (volatile bool forever = true; forever;) {
        }
        return r;
    }
    return r;
  }

 private:
  Fault fault_;
  bool escaped_ = false;
};

[[maybe_unused]] spot::MethodDescriptor Faulty(const char* name, Fault f) {
  return spot::DescribeMethod(
      spot::MethodLabels{name, name, name, 0, {}}, spot::OptionTable<NoOptions>{}, NoOptions{},
      [f](const NoOptions&) { return std::make_unique<FaultyPlanner>(f); },
      [](const NoOptions&) { return spot::DynamicLimits{1.0, 2.0}; });
}

}  // namespace

#if SPOT_TEST_PLUGIN == 1  // every fault, one method each
SPOTBENCH_PLUGIN(r) {
  r->add(Faulty("fault-throw", Fault::kThrow));
  r->add(Faulty("fault-nan", Fault::kNan));
  r->add(Faulty("fault-segv", Fault::kSegv));
  r->add(Faulty("fault-hang", Fault::kHang));
  r->add(Faulty("fault-escape", Fault::kEscape));
}
#elif SPOT_TEST_PLUGIN == 2  // no spotbench_register
extern "C" SPOTBENCH_PLUGIN_EXPORT int spotbench_plugin_abi_version() { return spot::kPluginAbiVersion; }
#elif SPOT_TEST_PLUGIN == 3  // another ABI version
extern "C" SPOTBENCH_PLUGIN_EXPORT int spotbench_plugin_abi_version() { return spot::kPluginAbiVersion + 1; }
extern "C" SPOTBENCH_PLUGIN_EXPORT void spotbench_register(spot::PluginRegistrar* r) { r->add(Faulty("fault-abi", Fault::kThrow)); }
#elif SPOT_TEST_PLUGIN == 4  // a name of a built-in method
SPOTBENCH_PLUGIN(r) { r->add(Faulty("straight", Fault::kThrow)); }
#elif SPOT_TEST_PLUGIN == 5  // an option whose default is outside its declared range
SPOTBENCH_PLUGIN(r) {
  spot::MethodDescriptor d = Faulty("fault-options", Fault::kThrow);
  spot::OptionDecl o;
  o.name = "gain";
  o.default_value = 5.0;
  o.min = 0.0;
  o.max = 1.0;
  d.options.push_back(o);
  r->add(std::move(d));
}
#endif
