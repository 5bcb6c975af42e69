// Just enough JSON for the control messages: a validating reader of one object, a bounded writer.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace redarm {
namespace d1 {

// One top-level value of an object: its raw text (valid JSON), and its kind.
struct JsonValue {
  enum Kind : uint8_t { kMissing, kString, kNumber, kBool, kNull, kNested };
  Kind kind = kMissing;
  const char* raw = nullptr;  // points into the parsed text
  size_t raw_len = 0;
};

// True when text[0..n) is exactly one JSON object (whitespace around allowed), nesting at most
// 8 deep. No allocation: values are found again with json_get.
bool json_is_object(const char* text, size_t n);
// The top-level value of key in a text json_is_object accepted (kMissing if absent).
JsonValue json_get(const char* text, size_t n, const char* key);
// Decodes a kString value into out (NUL-terminated, at most cap-1 chars; escapes decoded,
// non-ASCII \u as '?'). Returns false if the value is not a string or did not fit.
bool json_string(const JsonValue& v, char* out, size_t cap);

// Writes one object into a caller's buffer; on overflow the result is marked not ok().
class JsonOut {
 public:
  JsonOut(char* buf, size_t cap) : buf_(buf), cap_(cap) {}
  JsonOut& str(const char* key, const char* val, size_t len);
  JsonOut& str(const char* key, const char* val);
  JsonOut& num(const char* key, uint32_t val);
  JsonOut& boolean(const char* key, bool val);
  JsonOut& null(const char* key);
  JsonOut& raw(const char* key, const char* json, size_t len);  // an already valid JSON value
  // Closes the object; returns the length, or 0 if it did not fit.
  size_t finish();
  bool ok() const { return ok_; }

 private:
  void key(const char* k);
  void put(char c);
  void put(const char* s, size_t n);
  char* buf_;
  size_t cap_;
  size_t len_ = 0;
  bool ok_ = true;
  bool first_ = true;
};

}  // namespace d1
}  // namespace redarm
