// Minimal JSON reader and writer for the control messages (see json_lite.h).
#include "core/json_lite.h"

#include <string.h>

namespace redarm {
namespace d1 {
namespace {

struct Scan {
  const char* s;
  size_t n;
  size_t i;
  void ws() {
    while (i < n && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) i++;
  }
  bool lit(const char* w) {
    size_t k = strlen(w);
    if (n - i < k || memcmp(s + i, w, k) != 0) return false;
    i += k;
    return true;
  }
  bool string() {
    if (i >= n || s[i] != '"') return false;
    for (i++; i < n; i++) {
      unsigned char c = (unsigned char)s[i];
      if (c == '"') { i++; return true; }
      if (c < 0x20) return false;
      if (c == '\\') {
        if (++i >= n) return false;
        char e = s[i];
        if (e == 'u') {
          for (int k = 0; k < 4; k++) {
            if (++i >= n) return false;
            char h = s[i];
            bool hex = (h >= '0' && h <= '9') || (h >= 'a' && h <= 'f') || (h >= 'A' && h <= 'F');
            if (!hex) return false;
          }
        } else if (!strchr("\"\\/bfnrt", e) || e == 0) {
          return false;
        }
      }
    }
    return false;
  }
  bool digits() {
    size_t b = i;
    while (i < n && s[i] >= '0' && s[i] <= '9') i++;
    return i > b;
  }
  bool number() {
    if (i < n && s[i] == '-') i++;
    if (!digits()) return false;
    if (i < n && s[i] == '.') { i++; if (!digits()) return false; }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
      i++;
      if (i < n && (s[i] == '+' || s[i] == '-')) i++;
      if (!digits()) return false;
    }
    return true;
  }
  bool value(int depth, JsonValue::Kind* kind) {
    ws();
    if (i >= n) return false;
    char c = s[i];
    if (c == '"') { *kind = JsonValue::kString; return string(); }
    if (c == '{' || c == '[') { *kind = JsonValue::kNested; return container(depth + 1); }
    if (c == 't') { *kind = JsonValue::kBool; return lit("true"); }
    if (c == 'f') { *kind = JsonValue::kBool; return lit("false"); }
    if (c == 'n') { *kind = JsonValue::kNull; return lit("null"); }
    *kind = JsonValue::kNumber;
    return number();
  }
  bool container(int depth) {
    if (depth > 8) return false;
    char open = s[i++];
    char close = open == '{' ? '}' : ']';
    ws();
    if (i < n && s[i] == close) { i++; return true; }
    for (;;) {
      JsonValue::Kind k;
      if (open == '{') {
        ws();
        if (!string()) return false;
        ws();
        if (i >= n || s[i] != ':') return false;
        i++;
      }
      if (!value(depth, &k)) return false;
      ws();
      if (i >= n) return false;
      if (s[i] == close) { i++; return true; }
      if (s[i] != ',') return false;
      i++;
    }
  }
};

}  // namespace

bool json_is_object(const char* text, size_t n) {
  Scan sc{text, n, 0};
  sc.ws();
  if (sc.i >= n || text[sc.i] != '{') return false;
  if (!sc.container(1)) return false;
  sc.ws();
  return sc.i == n;
}

JsonValue json_get(const char* text, size_t n, const char* key) {
  JsonValue out;
  Scan sc{text, n, 0};
  sc.ws();
  sc.i++;  // '{'
  size_t klen = strlen(key);
  for (;;) {
    sc.ws();
    if (sc.i >= n || text[sc.i] != '"') return out;
    size_t kb = sc.i + 1;
    if (!sc.string()) return out;
    size_t ke = sc.i - 1;
    sc.ws();
    sc.i++;  // ':'
    sc.ws();
    size_t vb = sc.i;
    JsonValue::Kind kind;
    if (!sc.value(1, &kind)) return out;
    if (ke - kb == klen && memcmp(text + kb, key, klen) == 0) {
      out.kind = kind;
      out.raw = text + vb;
      out.raw_len = sc.i - vb;
      return out;  // first occurrence wins
    }
    sc.ws();
    if (sc.i >= n || text[sc.i] != ',') return out;
    sc.i++;
  }
}

bool json_string(const JsonValue& v, char* out, size_t cap) {
  if (v.kind != JsonValue::kString || cap == 0) return false;
  size_t o = 0;
  for (size_t i = 1; i + 1 < v.raw_len; i++) {
    char c = v.raw[i];
    if (c == '\\') {
      char e = v.raw[++i];
      switch (e) {
        case 'n': c = '\n'; break;
        case 't': c = '\t'; break;
        case 'r': c = '\r'; break;
        case 'b': c = '\b'; break;
        case 'f': c = '\f'; break;
        case 'u': {
          unsigned code = 0;
          for (int k = 0; k < 4; k++) {
            char h = v.raw[++i];
            code = code * 16 + (unsigned)(h <= '9' ? h - '0' : (h | 0x20) - 'a' + 10);
          }
          c = code < 0x80 ? (char)code : '?';
          break;
        }
        default: c = e;
      }
    }
    if (o + 1 >= cap) { out[o] = 0; return false; }
    out[o++] = c;
  }
  out[o] = 0;
  return true;
}

void JsonOut::put(char c) {
  if (len_ + 1 < cap_) buf_[len_++] = c; else ok_ = false;
}

void JsonOut::put(const char* s, size_t n) {
  for (size_t i = 0; i < n; i++) put(s[i]);
}

void JsonOut::key(const char* k) {
  put(first_ ? '{' : ',');
  first_ = false;
  put('"');
  put(k, strlen(k));
  put('"');
  put(':');
}

JsonOut& JsonOut::str(const char* k, const char* val, size_t n) {
  static const char kHex[] = "0123456789abcdef";
  key(k);
  put('"');
  for (size_t i = 0; i < n; i++) {
    unsigned char c = (unsigned char)val[i];
    if (c == '"' || c == '\\') { put('\\'); put((char)c); }
    else if (c < 0x20 || c > 0x7E) { put("\\u00", 4); put(kHex[c >> 4]); put(kHex[c & 15]); }
    else put((char)c);
  }
  put('"');
  return *this;
}

JsonOut& JsonOut::str(const char* k, const char* val) { return str(k, val, strlen(val)); }

JsonOut& JsonOut::num(const char* k, uint32_t val) {
  char tmp[11];
  size_t n = 0;
  do { tmp[n++] = (char)('0' + val % 10); val /= 10; } while (val);
  key(k);
  while (n) put(tmp[--n]);
  return *this;
}

JsonOut& JsonOut::boolean(const char* k, bool val) {
  key(k);
  put(val ? "true" : "false", val ? 4 : 5);
  return *this;
}

JsonOut& JsonOut::null(const char* k) {
  key(k);
  put("null", 4);
  return *this;
}

JsonOut& JsonOut::raw(const char* k, const char* json, size_t n) {
  key(k);
  put(json, n);
  return *this;
}

size_t JsonOut::finish() {
  if (first_) put('{');
  put('}');
  if (!ok_) return 0;
  buf_[len_] = 0;
  return len_;
}

}  // namespace d1
}  // namespace redarm
