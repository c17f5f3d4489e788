#include <gtest/gtest.h>

#include <set>

#include "spot/loop/method_registry.hpp"
#include "spot/spot/spot_planner.hpp"

namespace spot::loop {
namespace {

scenario::MethodSpec Spec(const std::string& name) {
  scenario::MethodSpec m;
  m.name = name;
  m.mark = {"campaign.yaml", 3, 5};
  return m;
}

scenario::MethodSpec Variant(const std::string& name, const std::string& base) {
  scenario::MethodSpec m = Spec(name);
  m.base = base;
  m.base_mark = {"campaign.yaml", 3, 20};
  return m;
}

TEST(MethodRegistry, BuiltinHasStraightAndBuildsIt) {
  const MethodRegistry r = BuiltinMethods();
  ASSERT_TRUE(r.contains("straight"));
  std::string err;
  auto p = r.create(Spec("straight"), &err);
  ASSERT_TRUE(p) << err;
  EXPECT_EQ(p->name(), "straight");
}

TEST(MethodRegistry, EveryBuiltinDescriptorIsWellFormed) {
  const MethodRegistry r = BuiltinMethods();
  for (const std::string& n : r.names()) EXPECT_EQ(CheckDescriptor(*r.find(n)), "") << n;
}

TEST(MethodRegistry, OptionsReachThePlannerAndItsCaps) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_speed_mps"] = scenario::OptionValue{2.5, {"campaign.yaml", 4, 7}};
  m.options["period_s"] = scenario::OptionValue{0.4, {"campaign.yaml", 5, 7}};
  std::string err;
  auto p = r.create(m, &err);
  ASSERT_TRUE(p) << err;
  EXPECT_DOUBLE_EQ(p->period_s(), 0.4);
  DynamicLimits caps;
  ASSERT_TRUE(r.caps(m, &caps));
  EXPECT_DOUBLE_EQ(caps.max_speed_mps, 2.5);
  EXPECT_DOUBLE_EQ(caps.max_accel_mps2, 2.0);
}

TEST(MethodRegistry, UnknownOptionIsAnErrorAtItsSourceMark) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_sped_mps"] = scenario::OptionValue{2.5, {"campaign.yaml", 4, 7}};
  const std::string err = r.validate(m);
  EXPECT_EQ(err.rfind("campaign.yaml:4:7: error: unknown option 'max_sped_mps'", 0), 0u) << err;
  EXPECT_NE(err.find("did you mean 'max_speed_mps'"), std::string::npos) << err;
  std::string err2;
  EXPECT_FALSE(r.create(m, &err2));
  EXPECT_EQ(err, err2);
}

TEST(MethodRegistry, RenamedOptionIsRefusedWithItsNewName) {
  const MethodRegistry r = BuiltinMethods();
  for (const char* name : {"super-5", "sogm"}) {
    scenario::MethodSpec m = Spec(name);
    m.options["replan_period_s"] = scenario::OptionValue{0.2, {"c.yaml", 6, 9}};
    const std::string err = r.validate(m);
    EXPECT_EQ(err.rfind("c.yaml:6:9: error:", 0), 0u) << err;
    EXPECT_NE(err.find("renamed 'period_s'"), std::string::npos) << err;
  }
}

TEST(MethodRegistry, WrongTypeAndOutOfRangeAreErrorsAtTheirMark) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_speed_mps"] = scenario::OptionValue{std::string("fast"), {"c.yaml", 9, 2}};
  std::string err = r.validate(m);
  EXPECT_EQ(err.rfind("c.yaml:9:2: error: option 'max_speed_mps'", 0), 0u) << err;
  EXPECT_NE(err.find("must be double"), std::string::npos) << err;
  // The declared range [0.01, 50] of the speed: -1 and 51 are refused, 50 is accepted.
  for (double v : {-1.0, 0.0, 51.0}) {
    m.options["max_speed_mps"] = scenario::OptionValue{v, {"c.yaml", 9, 2}};
    err = r.validate(m);
    EXPECT_NE(err.find("is outside [0.01, 50]"), std::string::npos) << v << ": " << err;
  }
  m.options["max_speed_mps"] = scenario::OptionValue{50.0, {"c.yaml", 9, 2}};
  EXPECT_EQ(r.validate(m), "");
}

TEST(MethodRegistry, UnknownMethodIsAnErrorAtTheMethodMark) {
  const MethodRegistry r = BuiltinMethods();
  const std::string err = r.validate(Spec("nope"));
  EXPECT_EQ(err.rfind("campaign.yaml:3:5: error: unknown method 'nope'", 0), 0u) << err;
}

TEST(MethodRegistry, VariantRunsItsBaseWithItsOptions) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec v = Variant("spot-500", "spot");
  v.options["initial_samples"] = scenario::OptionValue{500.0, {"c.yaml", 4, 4}};
  ASSERT_EQ(r.validate(v), "");
  std::string err;
  auto p = r.create(v, &err);
  ASSERT_TRUE(p) << err;
  const auto* spot = dynamic_cast<const SpotPlanner*>(p.get());
  ASSERT_NE(spot, nullptr);
  EXPECT_EQ(spot->options().initial_samples, 500);
  EXPECT_TRUE(spot->options().enable_backup);
  // Resolved: every declared option of the base, the variant's value where it sets one.
  const OptionValues resolved = r.resolve(v);
  EXPECT_EQ(resolved.size(), r.find("spot")->options.size());
  EXPECT_EQ(std::get<double>(resolved.at("initial_samples")), 500.0);
  EXPECT_EQ(std::get<double>(resolved.at("refine_samples")), 150.0);
}

TEST(MethodRegistry, VariantWithUnknownBaseOrARegisteredNameIsRefused) {
  const MethodRegistry r = BuiltinMethods();
  std::string err = r.validate(Variant("spot-500", "spto"));
  EXPECT_EQ(err.rfind("campaign.yaml:3:20: error: unknown base method 'spto'; did you mean 'spot'?", 0), 0u) << err;
  err = r.validate(Variant("sogm", "spot"));
  EXPECT_EQ(err.rfind("campaign.yaml:3:5: error: variant name 'sogm' is a registered method", 0), 0u) << err;
  scenario::MethodSpec v = Variant("spot-x", "spot");
  v.options["initial_sample"] = scenario::OptionValue{500.0, {"c.yaml", 7, 8}};
  err = r.validate(v);
  EXPECT_EQ(err.rfind("c.yaml:7:8: error: unknown option 'initial_sample' for method 'spot'", 0), 0u) << err;
}

TEST(MethodRegistry, PaperMethodsInThePaperRowOrder) {
  const std::vector<std::string> expected = {"spot", "spot-nobackup", "sogm", "super-5", "super-1"};
  EXPECT_EQ(BuiltinMethods().paper_methods(), expected);
}

TEST(MethodRegistry, AddNewRefusesClashesAndBadTables) {
  MethodRegistry r = BuiltinMethods();
  EXPECT_NE(r.add_new(PlainMethod("spot", [] { return std::unique_ptr<Planner>(); })).find("already registered"),
            std::string::npos);
  MethodDescriptor bad = PlainMethod("mine", [] { return std::unique_ptr<Planner>(); });
  OptionDecl o;
  o.name = "n";
  o.type = OptionType::kInt;
  o.default_value = 2.5;  // not an integer
  bad.options.push_back(o);
  EXPECT_NE(r.add_new(bad).find("default must be int"), std::string::npos) << r.add_new(bad);
  bad.options[0].default_value = 3.0;
  bad.options[0].min = 5;  // default below its own range
  EXPECT_NE(r.add_new(bad).find("outside"), std::string::npos);
  bad.options[0].min = 0;
  EXPECT_EQ(r.add_new(bad), "");
  EXPECT_TRUE(r.contains("mine"));
}

TEST(MethodRegistry, IntOptionsRejectFractions) {
  struct Opt {
    int n = 1;
  };
  OptionTable<Opt> t;
  t.add("n", &Opt::n, "count");
  MethodRegistry r;
  r.add(DescribeMethod(MethodLabels{"m", "", "", 0, {}}, t, Opt{}, [](const Opt&) { return std::unique_ptr<Planner>(); },
                       nullptr));
  scenario::MethodSpec m = Spec("m");
  m.options["n"] = scenario::OptionValue{2.5, {"f", 1, 1}};
  EXPECT_NE(r.validate(m).find("must be int"), std::string::npos);
  m.options["n"] = scenario::OptionValue{3.0, {"f", 1, 1}};
  EXPECT_EQ(r.validate(m), "");
}

// The context carries the scenario's vehicle and sensor; SPOT's tree takes the vehicle radius from
// it (and from nowhere else: no option carries it).
TEST(PlannerContext, CarriesTheScenarioAndReachesThePlanner) {
  scenario::ScenarioSpec s;
  s.vehicle.collision_radius_m = 0.17;
  s.sensor.mount_height_m = 0.25;
  s.sensor.range_m = 4.5;
  s.sensor.kind = scenario::SensorKind::kDepth;
  const DynamicLimits caps{1.5, 3.0};
  const PlannerContext c = PlannerContextOf(s, Aabb{Vec3(0, 0, 0), Vec3(1, 2, 3)}, &caps);
  EXPECT_EQ(c.vehicle_radius_m, 0.17);
  EXPECT_EQ(c.sensor_mount_height_m, 0.25);
  EXPECT_EQ(c.sensing_range_m, 4.5);
  EXPECT_EQ(c.sensor, PlannerContext::Sensor::kDepth);
  EXPECT_TRUE(c.has_caps);
  EXPECT_EQ(c.max_speed_mps, 1.5);
  std::string err;
  auto p = BuiltinMethods().create(Spec("spot"), &err);
  ASSERT_TRUE(p) << err;
  p->begin_trial(1, c);
  EXPECT_EQ(dynamic_cast<const SpotPlanner&>(*p).options().tree.robot_radius_m, 0.17);
}

}  // namespace
}  // namespace spot::loop
