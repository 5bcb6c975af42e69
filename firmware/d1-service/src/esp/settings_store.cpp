// /settings.txt on LittleFS: the key=value form of core/settings.h, validated before use.
#include <LittleFS.h>

#include "esp/globals.h"

namespace redarm {
namespace d1 {
namespace esp {

bool settings_load(Settings* s) {
  File f = LittleFS.open("/settings.txt", "r");
  if (!f) return false;
  char text[512];
  size_t n = f.size() < sizeof text ? f.size() : sizeof text - 1;
  int got = f.read((uint8_t*)text, n);
  f.close();
  if (got <= 0) return false;
  return settings_parse(s, text, (size_t)got) == SettingsError::kOk;  // all or nothing
}

bool settings_save(const Settings& s) {
  char text[512];
  size_t n = settings_format(s, text, sizeof text);
  if (n == 0) return false;
  File f = LittleFS.open("/settings.tmp", "w");
  if (!f) return false;
  bool ok = f.write((const uint8_t*)text, n) == n;
  f.close();
  // Write then rename, so a power cut never leaves a half file.
  return ok && LittleFS.rename("/settings.tmp", "/settings.txt");
}

}  // namespace esp
}  // namespace d1
}  // namespace redarm
