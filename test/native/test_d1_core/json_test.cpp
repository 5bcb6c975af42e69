// The control-message JSON reader and writer, and line_max agreeing with docs/protocol.json.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "core/config.h"
#include "core/json_lite.h"

using namespace redarm::d1;

static bool obj(const std::string& s) { return json_is_object(s.data(), s.size()); }

TEST(D1Json, ValidatesObjects) {
  EXPECT_TRUE(obj("{}"));
  EXPECT_TRUE(obj(" {\"type\":\"ping\",\"id\":-1.5e3,\"x\":[1,{\"a\":null}],\"b\":true} "));
  EXPECT_FALSE(obj("[]"));
  EXPECT_FALSE(obj("{\"type\":}"));
  EXPECT_FALSE(obj("{\"type\":\"a\"} x"));
  EXPECT_FALSE(obj("{\"a\":1,}"));
  EXPECT_FALSE(obj("{\"a\":\"\x01\"}"));
  EXPECT_FALSE(obj("{\"a\":01x}"));
  EXPECT_FALSE(obj(std::string(20, '[').insert(0, "{\"a\":")));  // too deep
  EXPECT_FALSE(obj("{\"a\":\"\\q\"}"));
}

TEST(D1Json, GetAndDecode) {
  std::string s = "{\"id\":{\"type\":\"x\"},\"type\":\"he\\u006clo\",\"name\":\"caf\\u00e9\\n\"}";
  ASSERT_TRUE(obj(s));
  char buf[32];
  JsonValue t = json_get(s.data(), s.size(), "type");
  ASSERT_EQ(t.kind, JsonValue::kString);
  ASSERT_TRUE(json_string(t, buf, sizeof buf));
  EXPECT_STREQ(buf, "hello");  // the nested "type" inside id is not top-level
  ASSERT_TRUE(json_string(json_get(s.data(), s.size(), "name"), buf, sizeof buf));
  EXPECT_STREQ(buf, "caf?\n");
  EXPECT_EQ(json_get(s.data(), s.size(), "nope").kind, JsonValue::kMissing);
  EXPECT_FALSE(json_string(json_get(s.data(), s.size(), "name"), buf, 3));
}

TEST(D1Json, WriterEscapesAndBounds) {
  char buf[64];
  JsonOut j(buf, sizeof buf);
  size_t n = j.str("line", "a\"b\\c\x01").num("n", 4294967295u).boolean("p", false).null("c").finish();
  EXPECT_EQ(std::string(buf, n), "{\"line\":\"a\\\"b\\\\c\\u0001\",\"n\":4294967295,\"p\":false,\"c\":null}");
  char small[8];
  JsonOut k(small, sizeof small);
  EXPECT_EQ(k.str("type", "hello").finish(), 0u);
}

TEST(D1Json, LineMaxMatchesProtocolJson) {
  std::ifstream f("docs/protocol.json");
  ASSERT_TRUE(f.good()) << "run from the repository root";
  std::stringstream ss;
  ss << f.rdbuf();
  std::string t = ss.str();
  size_t at = t.find("\"line_max\":");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(std::stoul(t.substr(at + 11)), kLineMax);
}
