// The JSON reader against hand-checked documents: values, exact 64-bit integers, escapes, and
// malformed input reported with its position (never a crash).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "spot/core/rng.hpp"
#include "spot/trace/json.hpp"

namespace spot::trace {
namespace {

JsonValue MustParse(const std::string& text) {
  JsonValue v;
  JsonError e;
  EXPECT_TRUE(ParseJson(text, &v, &e)) << text << " -> " << e.message << " at " << e.line << ":"
                                       << e.column;
  return v;
}

JsonError MustFail(const std::string& text, const JsonParseOptions& options = {}) {
  JsonValue v;
  JsonError e;
  EXPECT_FALSE(ParseJson(text, &v, &e, options)) << "accepted: " << text;
  EXPECT_TRUE(v.is_null());
  return e;
}

TEST(Json, ParsesEveryKindOfValue) {
  const JsonValue v = MustParse(
      R"( {"a": [1, -2.5, 3e2, 0.125E-1], "b": true, "c": false, "d": null, "e": "x\"y\\z", "f": {}} )");
  ASSERT_TRUE(v.is_object());
  ASSERT_EQ(v.size(), 6u);
  const JsonValue* a = v.find("a");
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->size(), 4u);
  EXPECT_EQ((*a)[0].as_number(), 1.0);
  EXPECT_EQ((*a)[1].as_number(), -2.5);
  EXPECT_EQ((*a)[2].as_number(), 300.0);
  EXPECT_EQ((*a)[3].as_number(), 0.0125);
  EXPECT_TRUE(v.find("b")->as_bool());
  EXPECT_FALSE(v.find("c")->as_bool());
  EXPECT_TRUE(v.find("d")->is_null());
  EXPECT_EQ(v.find("e")->as_string(), "x\"y\\z");
  EXPECT_TRUE(v.find("f")->is_object());
  EXPECT_EQ(v.find("zz"), nullptr);
  // Members keep input order.
  EXPECT_EQ(v.members()[0].first, "a");
  EXPECT_EQ(v.members()[5].first, "f");
}

TEST(Json, SixtyFourBitIntegersStayExact) {
  // 2^64 - 1 and 2^63 + 1 are not representable as doubles; the source text keeps them exact.
  const JsonValue v = MustParse("[18446744073709551615, 9223372036854775809, -9223372036854775808, 7.0, 2.5]");
  std::uint64_t u = 0;
  ASSERT_TRUE(v[0].to_uint64(&u));
  EXPECT_EQ(u, 18446744073709551615ull);
  ASSERT_TRUE(v[1].to_uint64(&u));
  EXPECT_EQ(u, 9223372036854775809ull);
  std::int64_t i = 0;
  EXPECT_FALSE(v[1].to_int64(&i));  // out of int64 range
  ASSERT_TRUE(v[2].to_int64(&i));
  EXPECT_EQ(i, std::numeric_limits<std::int64_t>::min());
  EXPECT_FALSE(v[2].to_uint64(&u));  // negative
  ASSERT_TRUE(v[3].to_int64(&i));
  EXPECT_EQ(i, 7);
  EXPECT_FALSE(v[4].to_int64(&i));  // not integral
}

TEST(Json, UnicodeEscapesBecomeUtf8) {
  const JsonValue v = MustParse(R"(["\u0041\u00e9\u20ac\ud83d\ude00", "a\/b\n\t"])");
  EXPECT_EQ(v[0].as_string(), "A\xC3\xA9\xE2\x82\xAC\xF0\x9F\x98\x80");
  EXPECT_EQ(v[1].as_string(), "a/b\n\t");
}

TEST(Json, ErrorsCarryLineAndColumn) {
  // Missing comma on line 3, column 8.
  JsonError e = MustFail("{\n  \"a\": 1,\n  \"b\": 2 \"c\": 3\n}");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(e.column, 10);
  EXPECT_NE(e.message.find("','"), std::string::npos) << e.message;

  e = MustFail("[1, 2,]");
  EXPECT_EQ(e.line, 1);
  EXPECT_EQ(e.column, 7);

  e = MustFail("[\"abc");
  EXPECT_EQ(e.column, 2);  // the unterminated string starts here
  EXPECT_NE(e.message.find("unterminated"), std::string::npos);
}

TEST(Json, RejectsWhatRfc8259Rejects) {
  for (const char* bad : {"", " ", "[", "]", "{", "{\"a\"}", "{\"a\":}", "{a:1}", "[01]", "[1.]", "[.5]",
                          "[1e]", "[+1]", "[-]", "tru", "nul", "[true false]", "\"\\x\"", "\"\\u12\"",
                          "\"\\ud800\"", "\"\\udc00\"", "\"a\tb\"", "[1] 2", "NaN", "[Infinity]",
                          "1e400", "{\"a\":1,}", "[\"\\u00zz\"]", "'a'"}) {
    SCOPED_TRACE(bad);
    const JsonError e = MustFail(bad);
    EXPECT_FALSE(e.message.empty());
    EXPECT_GE(e.column, 1);
    EXPECT_LE(e.offset, std::string(bad).size());
  }
}

TEST(Json, NonFiniteLiteralsOnlyWhenAllowed) {
  JsonParseOptions opt;
  opt.allow_nonfinite = true;
  JsonValue v;
  JsonError e;
  ASSERT_TRUE(ParseJson("[NaN, Infinity, -Infinity, 1e-400]", &v, &e, opt)) << e.message;
  EXPECT_TRUE(std::isnan(v[0].as_number()));
  EXPECT_EQ(v[1].as_number(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(v[2].as_number(), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(v[3].as_number(), 0.0);  // underflow is a value, overflow an error
}

TEST(Json, DeepNestingIsAnErrorNotAStackOverflow) {
  const std::string deep(100000, '[');
  const JsonError e = MustFail(deep);
  EXPECT_NE(e.message.find("nesting"), std::string::npos) << e.message;
  JsonParseOptions opt;
  opt.max_depth = 3;
  MustFail("[[[[1]]]]", opt);
  JsonValue v;
  EXPECT_TRUE(ParseJson("[[[1]]]", &v, nullptr, opt));
}

TEST(Json, WriteThenParseIsIdentity) {
  const std::string text =
      R"({"type":"plan","t":1.25,"v":[1e-300,-0.0,123456789012345678],"s":"q\"\\\n\u0001","o":{"k":[[],{}]},"b":[true,false,null]})";
  const JsonValue v = MustParse(text);
  const std::string out = ToJson(v);
  EXPECT_EQ(MustParse(out), v);
  EXPECT_EQ(ToJson(MustParse(out)), out);
  // Constructed numbers (no source text) round-trip exactly through the shortest spelling.
  JsonValue arr = JsonValue::Array();
  Rng rng(42);
  for (int i = 0; i < 200; ++i) arr.push_back(JsonValue::Number(rng.normal() * std::pow(10.0, rng.uniform(-30, 30))));
  const JsonValue back = MustParse(ToJson(arr));
  ASSERT_EQ(back.size(), arr.size());
  for (std::size_t i = 0; i < arr.size(); ++i) EXPECT_EQ(back[i].as_number(), arr[i].as_number());
}

TEST(Json, RandomGarbageNeverCrashes) {
  // Mutations of a valid document: each either parses or fails with an in-range position.
  const std::string base = R"({"a":[1,2.5,{"b":"c\u00e9"}],"d":true,"e":null})";
  Rng rng(7);
  const std::string alphabet = "{}[]\",:\\u0123456789.eE+-tfnal \n";
  int failures = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string s = base;
    const int edits = 1 + static_cast<int>(rng.uniform_int(4));
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng.uniform_int(s.size() + 1);
      const int op = static_cast<int>(rng.uniform_int(3));
      const char c = alphabet[rng.uniform_int(alphabet.size())];
      if (op == 0 && at < s.size()) s.erase(at, 1);
      else if (op == 1) s.insert(at, 1, c);
      else if (at < s.size()) s[at] = c;
    }
    JsonValue v;
    JsonError e;
    if (!ParseJson(s, &v, &e)) {
      ++failures;
      EXPECT_LE(e.offset, s.size());
      EXPECT_GE(e.line, 1);
    } else {
      EXPECT_EQ(MustParse(ToJson(v)), v);
    }
  }
  EXPECT_GT(failures, 1000);  // most mutations break the document
}

}  // namespace
}  // namespace spot::trace
