#include "spot/trace/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace spot::trace {

const char* to_string(JsonType t) {
  switch (t) {
    case JsonType::kNull: return "null";
    case JsonType::kBool: return "bool";
    case JsonType::kNumber: return "number";
    case JsonType::kString: return "string";
    case JsonType::kArray: return "array";
    case JsonType::kObject: return "object";
  }
  return "unknown";
}

JsonValue JsonValue::Bool(bool b) {
  JsonValue v;
  v.type_ = JsonType::kBool;
  v.bool_ = b;
  return v;
}

JsonValue JsonValue::Number(double x, std::string text) {
  JsonValue v;
  v.type_ = JsonType::kNumber;
  v.number_ = x;
  v.text_ = std::move(text);
  return v;
}

JsonValue JsonValue::String(std::string s) {
  JsonValue v;
  v.type_ = JsonType::kString;
  v.text_ = std::move(s);
  return v;
}

JsonValue JsonValue::Array() {
  JsonValue v;
  v.type_ = JsonType::kArray;
  return v;
}

JsonValue JsonValue::Object() {
  JsonValue v;
  v.type_ = JsonType::kObject;
  return v;
}

namespace {

// An integer spelling (optional '-', digits only): the exact value comes from the text, not from
// the double, because seeds are 64-bit and a double holds only 53 bits.
bool IsIntegerText(const std::string& s) {
  if (s.empty()) return false;
  std::size_t i = (s[0] == '-') ? 1 : 0;
  if (i == s.size()) return false;
  for (; i < s.size(); ++i)
    if (s[i] < '0' || s[i] > '9') return false;
  return true;
}

}  // namespace

bool JsonValue::to_int64(std::int64_t* out) const {
  if (!is_number()) return false;
  if (IsIntegerText(text_)) {
    std::int64_t v = 0;
    const auto r = std::from_chars(text_.data(), text_.data() + text_.size(), v);
    if (r.ec != std::errc() || r.ptr != text_.data() + text_.size()) return false;
    *out = v;
    return true;
  }
  // Spelled with a fraction or exponent (or constructed): accept exact integral doubles only.
  if (!std::isfinite(number_) || std::floor(number_) != number_) return false;
  if (number_ < -9.2233720368547758e18 || number_ >= 9.2233720368547758e18) return false;
  *out = static_cast<std::int64_t>(number_);
  return true;
}

bool JsonValue::to_uint64(std::uint64_t* out) const {
  if (!is_number()) return false;
  if (IsIntegerText(text_)) {
    if (text_[0] == '-') return text_ == "-0" ? (*out = 0, true) : false;
    std::uint64_t v = 0;
    const auto r = std::from_chars(text_.data(), text_.data() + text_.size(), v);
    if (r.ec != std::errc() || r.ptr != text_.data() + text_.size()) return false;
    *out = v;
    return true;
  }
  if (!std::isfinite(number_) || std::floor(number_) != number_) return false;
  if (number_ < 0.0 || number_ >= 1.8446744073709552e19) return false;
  *out = static_cast<std::uint64_t>(number_);
  return true;
}

const JsonValue* JsonValue::find(std::string_view key) const {
  if (!is_object()) return nullptr;
  for (const Member& m : members_)
    if (m.first == key) return &m.second;
  return nullptr;
}

void JsonValue::push_back(JsonValue v) {
  if (is_null()) type_ = JsonType::kArray;
  items_.push_back(std::move(v));
}

void JsonValue::add_member(std::string key, JsonValue v) {
  if (is_null()) type_ = JsonType::kObject;
  members_.emplace_back(std::move(key), std::move(v));
}

bool JsonValue::operator==(const JsonValue& o) const {
  if (type_ != o.type_) return false;
  switch (type_) {
    case JsonType::kNull: return true;
    case JsonType::kBool: return bool_ == o.bool_;
    case JsonType::kNumber:
      // NaN == NaN here: a tree compares equal to its own round trip.
      return number_ == o.number_ || (std::isnan(number_) && std::isnan(o.number_));
    case JsonType::kString: return text_ == o.text_;
    case JsonType::kArray: return items_ == o.items_;
    case JsonType::kObject: return members_ == o.members_;
  }
  return false;
}

namespace {

// Recursive-descent parser over a string_view. Depth is bounded by options.max_depth, so hostile
// nesting cannot overflow the stack; every read is bounds-checked, so truncated input cannot crash.
class Parser {
 public:
  Parser(std::string_view text, const JsonParseOptions& options) : s_(text), opt_(options) {}

  bool parse(JsonValue* out, JsonError* error) {
    skip_ws();
    JsonValue v;
    if (!value(&v, 0)) return report(error);
    skip_ws();
    if (pos_ != s_.size()) {
      fail("unexpected text after the JSON value");
      return report(error);
    }
    *out = std::move(v);
    return true;
  }

 private:
  bool report(JsonError* error) {
    if (error) {
      error->message = message_;
      error->offset = fail_pos_;
      error->line = 1;
      error->column = 1;
      for (std::size_t i = 0; i < fail_pos_ && i < s_.size(); ++i) {
        if (s_[i] == '\n') {
          ++error->line;
          error->column = 1;
        } else {
          ++error->column;
        }
      }
    }
    return false;
  }

  bool fail(const std::string& msg) { return fail_at(pos_, msg); }
  bool fail_at(std::size_t at, const std::string& msg) {
    message_ = msg;
    fail_pos_ = at;
    return false;
  }

  bool at_end() const { return pos_ >= s_.size(); }
  char peek() const { return at_end() ? '\0' : s_[pos_]; }

  void skip_ws() {
    while (!at_end()) {
      const char c = s_[pos_];
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r') ++pos_;
      else break;
    }
  }

  bool literal(std::string_view word) {
    if (s_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  bool value(JsonValue* out, int depth) {
    if (at_end()) return fail("unexpected end of input, expected a value");
    const char c = peek();
    switch (c) {
      case '{': return object(out, depth);
      case '[': return array(out, depth);
      case '"': {
        std::string str;
        if (!string(&str)) return false;
        *out = JsonValue::String(std::move(str));
        return true;
      }
      case 't':
        if (literal("true")) { *out = JsonValue::Bool(true); return true; }
        break;
      case 'f':
        if (literal("false")) { *out = JsonValue::Bool(false); return true; }
        break;
      case 'n':
        if (literal("null")) { *out = JsonValue(); return true; }
        break;
      default:
        if (c == '-' || (c >= '0' && c <= '9')) return number(out);
        if (opt_.allow_nonfinite) return nonfinite(out);
        break;
    }
    if (opt_.allow_nonfinite && (c == 'N' || c == 'I')) return nonfinite(out);
    return fail(std::string("unexpected character '") + printable(c) + "', expected a value");
  }

  bool nonfinite(JsonValue* out) {
    if (literal("NaN")) {
      *out = JsonValue::Number(std::numeric_limits<double>::quiet_NaN(), "NaN");
      return true;
    }
    if (literal("Infinity")) {
      *out = JsonValue::Number(std::numeric_limits<double>::infinity(), "Infinity");
      return true;
    }
    if (literal("-Infinity")) {
      *out = JsonValue::Number(-std::numeric_limits<double>::infinity(), "-Infinity");
      return true;
    }
    return fail(std::string("unexpected character '") + printable(peek()) + "', expected a value");
  }

  static std::string printable(char c) {
    if (c >= 0x20 && c < 0x7f) return std::string(1, c);
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
    return buf;
  }

  // number = [ '-' ] int [ frac ] [ exp ], int = '0' | [1-9][0-9]*, as RFC 8259 spells it.
  bool number(JsonValue* out) {
    const std::size_t start = pos_;
    if (peek() == '-') {
      ++pos_;
      if (opt_.allow_nonfinite && literal("Infinity")) {
        *out = JsonValue::Number(-std::numeric_limits<double>::infinity(), "-Infinity");
        return true;
      }
    }
    if (peek() == '0') {
      ++pos_;
      if (peek() >= '0' && peek() <= '9') return fail("leading zeros are not allowed in a number");
    } else if (peek() >= '1' && peek() <= '9') {
      while (peek() >= '0' && peek() <= '9') ++pos_;
    } else {
      return fail("expected a digit");
    }
    if (peek() == '.') {
      ++pos_;
      if (!(peek() >= '0' && peek() <= '9')) return fail("expected a digit after '.'");
      while (peek() >= '0' && peek() <= '9') ++pos_;
    }
    if (peek() == 'e' || peek() == 'E') {
      ++pos_;
      if (peek() == '+' || peek() == '-') ++pos_;
      if (!(peek() >= '0' && peek() <= '9')) return fail("expected a digit in the exponent");
      while (peek() >= '0' && peek() <= '9') ++pos_;
    }
    const std::string_view tok = s_.substr(start, pos_ - start);
    double x = 0.0;
    // from_chars is locale-independent (strtod is not) and reports overflow as result_out_of_range.
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), x);
    if (r.ec == std::errc::result_out_of_range) {
      // Overflow to +-inf is a parse error; underflow to zero is a value.
      bool tiny = false;
      for (std::size_t i = 0; i < tok.size(); ++i)
        if ((tok[i] == 'e' || tok[i] == 'E') && i + 1 < tok.size() && tok[i + 1] == '-') tiny = true;
      if (!tiny) return fail_at(start, "number out of range");
      x = 0.0;
    } else if (r.ec != std::errc() || r.ptr != tok.data() + tok.size()) {
      return fail_at(start, "malformed number");
    }
    *out = JsonValue::Number(x, std::string(tok));
    return true;
  }

  bool hex4(unsigned* out) {
    if (pos_ + 4 > s_.size()) return fail("truncated \\u escape");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char c = s_[pos_ + i];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= static_cast<unsigned>(c - '0');
      else if (c >= 'a' && c <= 'f') v |= static_cast<unsigned>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= static_cast<unsigned>(c - 'A' + 10);
      else return fail_at(pos_ + i, "invalid hex digit in \\u escape");
    }
    pos_ += 4;
    *out = v;
    return true;
  }

  static void append_utf8(unsigned cp, std::string* s) {
    if (cp < 0x80) {
      s->push_back(static_cast<char>(cp));
    } else if (cp < 0x800) {
      s->push_back(static_cast<char>(0xC0 | (cp >> 6)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
      s->push_back(static_cast<char>(0xE0 | (cp >> 12)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    } else {
      s->push_back(static_cast<char>(0xF0 | (cp >> 18)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
      s->push_back(static_cast<char>(0x80 | (cp & 0x3F)));
    }
  }

  bool string(std::string* out) {
    const std::size_t open = pos_;
    ++pos_;  // opening quote
    while (true) {
      if (at_end()) return fail_at(open, "unterminated string");
      const char c = s_[pos_];
      if (c == '"') {
        ++pos_;
        return true;
      }
      if (static_cast<unsigned char>(c) < 0x20) return fail("control character in a string");
      if (c != '\\') {
        out->push_back(c);
        ++pos_;
        continue;
      }
      ++pos_;
      if (at_end()) return fail_at(open, "unterminated string");
      const char e = s_[pos_++];
      switch (e) {
        case '"': out->push_back('"'); break;
        case '\\': out->push_back('\\'); break;
        case '/': out->push_back('/'); break;
        case 'b': out->push_back('\b'); break;
        case 'f': out->push_back('\f'); break;
        case 'n': out->push_back('\n'); break;
        case 'r': out->push_back('\r'); break;
        case 't': out->push_back('\t'); break;
        case 'u': {
          unsigned cp = 0;
          if (!hex4(&cp)) return false;
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            // A high surrogate must be followed by an escaped low surrogate.
            if (!(pos_ + 1 < s_.size() && s_[pos_] == '\\' && s_[pos_ + 1] == 'u'))
              return fail("unpaired high surrogate in \\u escape");
            pos_ += 2;
            unsigned lo = 0;
            if (!hex4(&lo)) return false;
            if (lo < 0xDC00 || lo > 0xDFFF) return fail("invalid low surrogate in \\u escape");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            return fail("unpaired low surrogate in \\u escape");
          }
          append_utf8(cp, out);
          break;
        }
        default:
          return fail_at(pos_ - 1, std::string("invalid escape '\\") + printable(e) + "'");
      }
    }
  }

  bool array(JsonValue* out, int depth) {
    if (depth >= opt_.max_depth) return fail("nesting deeper than the limit");
    ++pos_;  // '['
    JsonValue arr = JsonValue::Array();
    skip_ws();
    if (peek() == ']') {
      ++pos_;
      *out = std::move(arr);
      return true;
    }
    while (true) {
      skip_ws();
      JsonValue item;
      if (!value(&item, depth + 1)) return false;
      arr.push_back(std::move(item));
      skip_ws();
      if (at_end()) return fail("unexpected end of input, expected ',' or ']'");
      const char c = s_[pos_];
      if (c == ',') { ++pos_; continue; }
      if (c == ']') { ++pos_; break; }
      return fail(std::string("unexpected character '") + printable(c) + "', expected ',' or ']'");
    }
    *out = std::move(arr);
    return true;
  }

  bool object(JsonValue* out, int depth) {
    if (depth >= opt_.max_depth) return fail("nesting deeper than the limit");
    ++pos_;  // '{'
    JsonValue obj = JsonValue::Object();
    skip_ws();
    if (peek() == '}') {
      ++pos_;
      *out = std::move(obj);
      return true;
    }
    while (true) {
      skip_ws();
      if (peek() != '"') {
        if (at_end()) return fail("unexpected end of input, expected a member name");
        return fail("expected a member name in double quotes");
      }
      std::string key;
      if (!string(&key)) return false;
      skip_ws();
      if (peek() != ':') return fail("expected ':' after a member name");
      ++pos_;
      skip_ws();
      JsonValue v;
      if (!value(&v, depth + 1)) return false;
      obj.add_member(std::move(key), std::move(v));
      skip_ws();
      if (at_end()) return fail("unexpected end of input, expected ',' or '}'");
      const char c = s_[pos_];
      if (c == ',') { ++pos_; continue; }
      if (c == '}') { ++pos_; break; }
      return fail(std::string("unexpected character '") + printable(c) + "', expected ',' or '}'");
    }
    *out = std::move(obj);
    return true;
  }

  std::string_view s_;
  const JsonParseOptions& opt_;
  std::size_t pos_ = 0;
  std::string message_;
  std::size_t fail_pos_ = 0;
};

void WriteString(const std::string& s, std::string* out) {
  out->push_back('"');
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': *out += "\\\""; break;
      case '\\': *out += "\\\\"; break;
      case '\n': *out += "\\n"; break;
      case '\r': *out += "\\r"; break;
      case '\t': *out += "\\t"; break;
      case '\b': *out += "\\b"; break;
      case '\f': *out += "\\f"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          *out += buf;
        } else {
          out->push_back(ch);
        }
    }
  }
  out->push_back('"');
}

void Write(const JsonValue& v, std::string* out) {
  switch (v.type()) {
    case JsonType::kNull: *out += "null"; return;
    case JsonType::kBool: *out += v.as_bool() ? "true" : "false"; return;
    case JsonType::kNumber: {
      const double x = v.as_number();
      if (!std::isfinite(x)) {
        *out += "null";
      } else if (!v.number_text().empty()) {
        *out += v.number_text();
      } else {
        // Shortest spelling that reads back to the same double.
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, x);
        out->append(buf, r.ptr);
      }
      return;
    }
    case JsonType::kString: WriteString(v.as_string(), out); return;
    case JsonType::kArray: {
      out->push_back('[');
      for (std::size_t i = 0; i < v.items().size(); ++i) {
        if (i) out->push_back(',');
        Write(v.items()[i], out);
      }
      out->push_back(']');
      return;
    }
    case JsonType::kObject: {
      out->push_back('{');
      for (std::size_t i = 0; i < v.members().size(); ++i) {
        if (i) out->push_back(',');
        WriteString(v.members()[i].first, out);
        out->push_back(':');
        Write(v.members()[i].second, out);
      }
      out->push_back('}');
      return;
    }
  }
}

}  // namespace

bool ParseJson(std::string_view text, JsonValue* out, JsonError* error,
               const JsonParseOptions& options) {
  *out = JsonValue();
  Parser p(text, options);
  return p.parse(out, error);
}

std::string ToJson(const JsonValue& v) {
  std::string out;
  Write(v, &out);
  return out;
}

}  // namespace spot::trace
