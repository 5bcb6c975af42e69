// The D1's settings (access point, station mode, OTA password, take-over PIN): validation and a
// key=value text form stored as /settings.txt on LittleFS. Bad input changes nothing.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace redarm {
namespace d1 {

struct Settings {
  char ap_ssid[33];    // 1..32 printable ASCII
  char ap_pass[64];    // WPA2: 8..63 printable ASCII (never empty: never an open network)
  char ota_pass[64];   // 8..63; also guards POST /settings
  char sta_ssid[33];   // empty = station mode off
  char sta_pass[64];   // empty (open network) or 8..63
  char pin[17];        // empty = no PIN for take; else 4..16 printable
  uint8_t ap_channel;  // 1..13
};

enum class SettingsError : uint8_t {
  kOk, kSsidEmpty, kSsidTooLong, kApPassTooShort, kApPassTooLong, kOtaPassTooShort,
  kOtaPassTooLong, kStaSsidTooLong, kStaPassBad, kPinBad, kChannelBad, kNotAscii, kUnknownKey,
  kSyntax
};
const char* settings_error_text(SettingsError e);

// Factory defaults; ap_ssid gets "redarm-" and the last 3 bytes of the chip id in hex.
void settings_defaults(Settings* s, uint32_t chip_id);
SettingsError settings_validate(const Settings& s);
// Sets one key (ap_ssid, ap_pass, ota_pass, sta_ssid, sta_pass, pin, ap_channel) on a copy;
// the caller validates the whole and keeps the old settings on any error.
SettingsError settings_set(Settings* s, const char* key, const char* value);
// Applies "key=value\n" lines (blank lines and '#' comments skipped) to *s, all or nothing.
SettingsError settings_parse(Settings* s, const char* text, size_t len);
// Writes the key=value form; returns the length (0 if cap is too small).
size_t settings_format(const Settings& s, char* out, size_t cap);

}  // namespace d1
}  // namespace redarm
