#include <gtest/gtest.h>

#include "spot/loop/method_registry.hpp"

namespace spot::loop {
namespace {

scenario::MethodSpec Spec(const std::string& name) {
  scenario::MethodSpec m;
  m.name = name;
  m.mark = {"campaign.yaml", 3, 5};
  return m;
}

TEST(MethodRegistry, BuiltinHasStraightAndBuildsIt) {
  const MethodRegistry r = BuiltinMethods();
  ASSERT_TRUE(r.contains("straight"));
  std::string err;
  auto p = r.create(Spec("straight"), scenario::ScenarioSpec{}, &err);
  ASSERT_TRUE(p) << err;
  EXPECT_EQ(p->name(), "straight");
  EXPECT_DOUBLE_EQ(p->max_speed_mps(), 1.0);
}

TEST(MethodRegistry, OptionsReachThePlanner) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_speed_mps"] = scenario::OptionValue{2.5, {"campaign.yaml", 4, 7}};
  std::string err;
  auto p = r.create(m, scenario::ScenarioSpec{}, &err);
  ASSERT_TRUE(p) << err;
  EXPECT_DOUBLE_EQ(p->max_speed_mps(), 2.5);
}

TEST(MethodRegistry, UnknownOptionIsAnErrorAtItsSourceMark) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_sped_mps"] = scenario::OptionValue{2.5, {"campaign.yaml", 4, 7}};
  const std::string err = r.validate(m);
  EXPECT_EQ(err.rfind("campaign.yaml:4:7: error: unknown option 'max_sped_mps'", 0), 0u) << err;
  std::string err2;
  EXPECT_FALSE(r.create(m, scenario::ScenarioSpec{}, &err2));
  EXPECT_EQ(err, err2);
}

TEST(MethodRegistry, WrongTypeIsAnErrorAtItsSourceMark) {
  const MethodRegistry r = BuiltinMethods();
  scenario::MethodSpec m = Spec("straight");
  m.options["max_speed_mps"] = scenario::OptionValue{std::string("fast"), {"c.yaml", 9, 2}};
  const std::string err = r.validate(m);
  EXPECT_EQ(err.rfind("c.yaml:9:2: error: option 'max_speed_mps'", 0), 0u) << err;
  EXPECT_NE(err.find("must be double"), std::string::npos) << err;
}

TEST(MethodRegistry, UnknownMethodIsAnErrorAtTheMethodMark) {
  const MethodRegistry r = BuiltinMethods();
  const std::string err = r.validate(Spec("nope"));
  EXPECT_EQ(err.rfind("campaign.yaml:3:5: error: unknown method 'nope'", 0), 0u) << err;
}

TEST(MethodRegistry, IntOptionsRejectFractions) {
  struct Opt {
    int n = 1;
  };
  OptionTable<Opt> t;
  t.add("n", &Opt::n, "count");
  MethodRegistry r;
  r.add(MakeMethod("m", t, Opt{}, [](const Opt&, const scenario::ScenarioSpec&) { return std::unique_ptr<Planner>(); }));
  scenario::MethodSpec m = Spec("m");
  m.options["n"] = scenario::OptionValue{2.5, {"f", 1, 1}};
  EXPECT_NE(r.validate(m).find("must be int"), std::string::npos);
  m.options["n"] = scenario::OptionValue{3.0, {"f", 1, 1}};
  EXPECT_EQ(r.validate(m), "");
}

}  // namespace
}  // namespace spot::loop
