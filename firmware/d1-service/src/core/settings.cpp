// D1 settings validation and text form (see settings.h).
#include "core/settings.h"

#include <stdlib.h>
#include <string.h>

namespace redarm {
namespace d1 {
namespace {

bool printable(const char* v) {
  for (; *v; v++)
    if ((unsigned char)*v < 0x20 || (unsigned char)*v > 0x7E) return false;
  return true;
}

bool copy(char* dst, size_t cap, const char* v) {
  size_t n = strlen(v);
  if (n >= cap) return false;
  memcpy(dst, v, n + 1);
  return true;
}

}  // namespace

const char* settings_error_text(SettingsError e) {
  switch (e) {
    case SettingsError::kOk: return "ok";
    case SettingsError::kSsidEmpty: return "ap_ssid must not be empty";
    case SettingsError::kSsidTooLong: return "ap_ssid has at most 32 characters";
    case SettingsError::kApPassTooShort: return "ap_pass needs at least 8 characters (WPA2; the network is never open)";
    case SettingsError::kApPassTooLong: return "ap_pass has at most 63 characters";
    case SettingsError::kOtaPassTooShort: return "ota_pass needs at least 8 characters";
    case SettingsError::kOtaPassTooLong: return "ota_pass has at most 63 characters";
    case SettingsError::kStaSsidTooLong: return "sta_ssid has at most 32 characters";
    case SettingsError::kStaPassBad: return "sta_pass is empty (open network) or 8..63 characters";
    case SettingsError::kPinBad: return "pin is empty (none) or 4..16 characters";
    case SettingsError::kChannelBad: return "ap_channel is 1..13";
    case SettingsError::kNotAscii: return "settings take printable ASCII only";
    case SettingsError::kUnknownKey: return "unknown key (ap_ssid, ap_pass, ota_pass, sta_ssid, sta_pass, pin, ap_channel)";
    case SettingsError::kSyntax: return "expected key=value lines";
  }
  return "?";
}

void settings_defaults(Settings* s, uint32_t chip_id) {
  static const char kHex[] = "0123456789abcdef";
  memset(s, 0, sizeof *s);
  memcpy(s->ap_ssid, "redarm-", 7);
  for (int i = 0; i < 6; i++) s->ap_ssid[7 + i] = kHex[(chip_id >> (20 - 4 * i)) & 15];
  copy(s->ap_pass, sizeof s->ap_pass, "redarm-change-me");
  copy(s->ota_pass, sizeof s->ota_pass, "redarm-ota-change-me");
  s->ap_channel = 6;
}

SettingsError settings_validate(const Settings& s) {
  if (!printable(s.ap_ssid) || !printable(s.ap_pass) || !printable(s.ota_pass) ||
      !printable(s.sta_ssid) || !printable(s.sta_pass) || !printable(s.pin))
    return SettingsError::kNotAscii;
  size_t n = strlen(s.ap_ssid);
  if (n == 0) return SettingsError::kSsidEmpty;
  if (n > 32) return SettingsError::kSsidTooLong;
  n = strlen(s.ap_pass);
  if (n < 8) return SettingsError::kApPassTooShort;
  if (n > 63) return SettingsError::kApPassTooLong;
  n = strlen(s.ota_pass);
  if (n < 8) return SettingsError::kOtaPassTooShort;
  if (n > 63) return SettingsError::kOtaPassTooLong;
  if (strlen(s.sta_ssid) > 32) return SettingsError::kStaSsidTooLong;
  n = strlen(s.sta_pass);
  if (n != 0 && (n < 8 || n > 63)) return SettingsError::kStaPassBad;
  n = strlen(s.pin);
  if (n != 0 && (n < 4 || n > 16)) return SettingsError::kPinBad;
  if (s.ap_channel < 1 || s.ap_channel > 13) return SettingsError::kChannelBad;
  return SettingsError::kOk;
}

SettingsError settings_set(Settings* s, const char* key, const char* v) {
  if (!printable(v)) return SettingsError::kNotAscii;
  struct Field { const char* key; char* dst; size_t cap; SettingsError too_long; };
  const Field fields[] = {
      {"ap_ssid", s->ap_ssid, sizeof s->ap_ssid, SettingsError::kSsidTooLong},
      {"ap_pass", s->ap_pass, sizeof s->ap_pass, SettingsError::kApPassTooLong},
      {"ota_pass", s->ota_pass, sizeof s->ota_pass, SettingsError::kOtaPassTooLong},
      {"sta_ssid", s->sta_ssid, sizeof s->sta_ssid, SettingsError::kStaSsidTooLong},
      {"sta_pass", s->sta_pass, sizeof s->sta_pass, SettingsError::kStaPassBad},
      {"pin", s->pin, sizeof s->pin, SettingsError::kPinBad},
  };
  for (const Field& f : fields)
    if (strcmp(key, f.key) == 0) return copy(f.dst, f.cap, v) ? SettingsError::kOk : f.too_long;
  if (strcmp(key, "ap_channel") == 0) {
    char* end = nullptr;
    long ch = strtol(v, &end, 10);
    if (!*v || *end || ch < 1 || ch > 13) return SettingsError::kChannelBad;
    s->ap_channel = (uint8_t)ch;
    return SettingsError::kOk;
  }
  return SettingsError::kUnknownKey;
}

SettingsError settings_parse(Settings* s, const char* text, size_t len) {
  Settings next = *s;
  size_t i = 0;
  while (i < len) {
    size_t e = i;
    while (e < len && text[e] != '\n') e++;
    size_t le = e;
    if (le > i && text[le - 1] == '\r') le--;
    if (le > i && text[i] != '#') {
      char line[128];
      if (le - i >= sizeof line) return SettingsError::kSyntax;
      memcpy(line, text + i, le - i);
      line[le - i] = 0;
      char* eq = strchr(line, '=');
      if (!eq) return SettingsError::kSyntax;
      *eq = 0;
      SettingsError err = settings_set(&next, line, eq + 1);
      if (err != SettingsError::kOk) return err;
    }
    i = e + 1;
  }
  SettingsError err = settings_validate(next);
  if (err == SettingsError::kOk) *s = next;
  return err;
}

size_t settings_format(const Settings& s, char* out, size_t cap) {
  const char* keys[] = {"ap_ssid", "ap_pass", "ota_pass", "sta_ssid", "sta_pass", "pin"};
  const char* vals[] = {s.ap_ssid, s.ap_pass, s.ota_pass, s.sta_ssid, s.sta_pass, s.pin};
  size_t n = 0;
  for (int k = 0; k < 7; k++) {
    char chan[4] = {0};
    const char* key = k < 6 ? keys[k] : "ap_channel";
    const char* val = k < 6 ? vals[k] : chan;
    if (k == 6) {
      chan[0] = (char)('0' + s.ap_channel / 10);
      chan[1] = (char)('0' + s.ap_channel % 10);
      if (chan[0] == '0') { chan[0] = chan[1]; chan[1] = 0; }
    }
    size_t kl = strlen(key), vl = strlen(val);
    if (n + kl + vl + 3 > cap) return 0;
    memcpy(out + n, key, kl); n += kl;
    out[n++] = '=';
    memcpy(out + n, val, vl); n += vl;
    out[n++] = '\n';
  }
  out[n] = 0;
  return n;
}

}  // namespace d1
}  // namespace redarm
