// A small, strict JSON reader (RFC 8259) for trace files and other result files. No JSON library is
// among the project's dependencies, so this one is ours. It never throws on malformed input: parse
// errors come back with the byte offset, line and column where the input stopped making sense.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace spot::trace {

// The kind of a JSON value.
enum class JsonType { kNull, kBool, kNumber, kString, kArray, kObject };
// Lower-case name of a JSON type ("null", "bool", ...).
const char* to_string(JsonType t);

// A parsed JSON value: a tagged tree. Objects keep their members in input order (duplicate keys are
// kept; find() returns the first). Numbers keep their source text so 64-bit integers stay exact.
class JsonValue {
 public:
  // An object member.
  using Member = std::pair<std::string, JsonValue>;

  // null.
  JsonValue() = default;
  // A boolean.
  static JsonValue Bool(bool b);
  // A number; `text` is its source spelling (empty: formatted from the value when written).
  static JsonValue Number(double x, std::string text = {});
  // A string (UTF-8).
  static JsonValue String(std::string s);
  // An empty array.
  static JsonValue Array();
  // An empty object.
  static JsonValue Object();

  // Kind of this value.
  JsonType type() const { return type_; }
  // Type tests.
  bool is_null() const { return type_ == JsonType::kNull; }
  bool is_bool() const { return type_ == JsonType::kBool; }
  bool is_number() const { return type_ == JsonType::kNumber; }
  bool is_string() const { return type_ == JsonType::kString; }
  bool is_array() const { return type_ == JsonType::kArray; }
  bool is_object() const { return type_ == JsonType::kObject; }

  // The boolean (false unless is_bool()).
  bool as_bool() const { return bool_; }
  // The number (0 unless is_number()).
  double as_number() const { return number_; }
  // Source text of a number (may be empty for constructed numbers).
  const std::string& number_text() const { return text_; }
  // The number as an exact signed / unsigned 64-bit integer; false when it is not an integer in range.
  bool to_int64(std::int64_t* out) const;
  bool to_uint64(std::uint64_t* out) const;
  // The string (empty unless is_string()).
  const std::string& as_string() const { return text_; }

  // Array elements (empty unless is_array()).
  const std::vector<JsonValue>& items() const { return items_; }
  // Object members in input order (empty unless is_object()).
  const std::vector<Member>& members() const { return members_; }
  // Number of array elements or object members.
  std::size_t size() const { return is_array() ? items_.size() : members_.size(); }
  // Array element i (precondition: is_array() and i < size()).
  const JsonValue& operator[](std::size_t i) const { return items_[i]; }
  // First member named key, or nullptr (also when not an object).
  const JsonValue* find(std::string_view key) const;

  // Append an element (turns null into an array).
  void push_back(JsonValue v);
  // Append a member (turns null into an object).
  void add_member(std::string key, JsonValue v);

  // Structural equality (numbers by value, members in order).
  bool operator==(const JsonValue& o) const;
  bool operator!=(const JsonValue& o) const { return !(*this == o); }

 private:
  JsonType type_ = JsonType::kNull;
  bool bool_ = false;
  double number_ = 0.0;
  std::string text_;  // string value, or a number's source text
  std::vector<JsonValue> items_;
  std::vector<Member> members_;
};

// Where and why parsing stopped.
struct JsonError {
  // Human-readable reason ("expected ',' or ']'").
  std::string message;
  // Byte offset into the input (0-based).
  std::size_t offset = 0;
  // Line (1-based) and column (1-based, in bytes) of offset.
  int line = 1;
  int column = 1;
};

// Limits of the parser.
struct JsonParseOptions {
  // Deepest nesting of arrays/objects accepted (guards the stack against hostile input).
  int max_depth = 200;
  // Accept the non-standard literals NaN, Infinity and -Infinity (some writers emit them).
  bool allow_nonfinite = false;
};

// Parse one JSON text (surrounding whitespace allowed, nothing else after the value).
// Returns true and sets *out on success; false and sets *error otherwise (out is then left null).
bool ParseJson(std::string_view text, JsonValue* out, JsonError* error,
               const JsonParseOptions& options = {});

// Compact JSON text of a value (numbers with their source text when present, else 17 significant
// digits; non-finite numbers as null). ParseJson(ToJson(v)) == v for every finite tree.
std::string ToJson(const JsonValue& v);

}  // namespace spot::trace
