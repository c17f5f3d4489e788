// A tiny streaming JSON writer (objects, arrays, numbers, strings) for the JSONL trace files.
// Non-finite numbers are written as null (JSON has no NaN).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "spot/core/types.hpp"

namespace spot::loop {

class JsonWriter {
 public:
  // Start an object / array (as a value, or after key()).
  JsonWriter& begin_object();
  JsonWriter& end_object();
  JsonWriter& begin_array();
  JsonWriter& end_array();
  // The next value's key (inside an object).
  JsonWriter& key(std::string_view k);
  // Scalars.
  JsonWriter& value(double x);
  JsonWriter& value(std::int64_t x);
  JsonWriter& value(std::uint64_t x);
  JsonWriter& value(int x) { return value(static_cast<std::int64_t>(x)); }
  JsonWriter& value(bool b);
  JsonWriter& value(std::string_view s);
  JsonWriter& value(const char* s) { return value(std::string_view(s)); }
  JsonWriter& null();
  // [x, y, z].
  JsonWriter& value(const Vec3& v);
  // Shorthand: key then value.
  template <class T>
  JsonWriter& field(std::string_view k, const T& v) {
    key(k);
    return value(v);
  }
  // Text so far.
  const std::string& str() const { return out_; }
  // Start over.
  void clear();

 private:
  void separate();
  std::string out_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

// s with JSON string escapes, without the quotes.
std::string JsonEscape(std::string_view s);

}  // namespace spot::loop
