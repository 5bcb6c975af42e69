// 8 clients connecting and leaving 1,000 times, with a babbling Mega: no slot leaks, service up.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "core/hub.h"
#include "core/settings.h"
#include "core/wifi_state.h"
#include "fakes.h"

using namespace redarm::d1;

TEST(D1Soak, EightClientsThousandTimesNoLeak) {
  d1test::FakeWs ws;
  d1test::FakeUart uart;
  Hub hub(ws, uart);
  hub.set_wifi_up(true, 0);
  std::mt19937 rng(3);
  uint32_t now = 0, next_id = 1;
  uint32_t live[8] = {0};
  int accepted = 0, refused = 0;
  for (int round = 0; round < 1000; round++) {
    for (int k = 0; k < 8; k++) {
      uint32_t id = next_id++;
      live[k] = hub.on_connect(id, now) ? id : 0;
      accepted += live[k] != 0;
      refused += live[k] == 0;
    }
    EXPECT_EQ(hub.clients(), kMaxClients);
    for (int k = 0; k < 8; k++) {
      if (live[k]) hub.on_text(live[k], "{\"type\":\"take\"}", 15, now);
      if (live[k]) hub.on_text(live[k], "G4 P0", 5, now);
      if (live[k] && round % 7 == 0) hub.on_text(live[k], "!", 1, now);
    }
    std::string babble;
    for (int i = 0; i < 64; i++) babble += (char)(rng() & 0xFF);
    babble += "\nok\n@status state:idle\n";
    hub.on_mega_bytes((const uint8_t*)babble.data(), babble.size(), now);
    now += 7;
    hub.tick(now);
    uart.out.clear();
    for (int k = 7; k >= 0; k--)
      if (live[k]) hub.on_disconnect(live[k], now);
    EXPECT_EQ(hub.clients(), 0u);
    EXPECT_EQ(hub.controller(), 0u);
    ws.frames.clear();
    ws.closed.clear();
  }
  EXPECT_EQ(accepted, 4000);
  EXPECT_EQ(refused, 4000);
  EXPECT_LE(hub.awaiting(), kAwaitMax + 1);
  EXPECT_LE(hub.tx().used(), kTxQueueBytes);
  // Still serving afterwards.
  ASSERT_TRUE(hub.on_connect(next_id, now));
  hub.on_text(next_id, "M17", 3, now);
  EXPECT_NE(uart.out.find("M17\n"), std::string::npos);
}

TEST(D1Settings, ValidationAndRoundTrip) {
  Settings s;
  settings_defaults(&s, 0xABCDEF);
  EXPECT_STREQ(s.ap_ssid, "redarm-abcdef");
  EXPECT_EQ(settings_validate(s), SettingsError::kOk);
  Settings before = s;
  EXPECT_EQ(settings_parse(&s, "ap_pass=short\n", 14), SettingsError::kApPassTooShort);
  EXPECT_EQ(memcmp(&s, &before, sizeof s), 0);  // bad input changes nothing
  EXPECT_EQ(settings_parse(&s, "ap_pass=\n", 9), SettingsError::kApPassTooShort);  // never open
  EXPECT_EQ(settings_parse(&s, "ota_pass=1234567\n", 17), SettingsError::kOtaPassTooShort);
  EXPECT_EQ(settings_parse(&s, "sta_pass=abc\n", 13), SettingsError::kStaPassBad);
  EXPECT_EQ(settings_parse(&s, "ap_channel=14\n", 14), SettingsError::kChannelBad);
  EXPECT_EQ(settings_parse(&s, "colour=red\n", 11), SettingsError::kUnknownKey);
  EXPECT_EQ(settings_parse(&s, "garbage\n", 8), SettingsError::kSyntax);
  std::string ok = "# lab\nap_ssid=lab-arm\r\nap_pass=correct horse\nsta_ssid=lab\nsta_pass=labpass99\npin=4711\nap_channel=11\n";
  EXPECT_EQ(settings_parse(&s, ok.data(), ok.size()), SettingsError::kOk);
  EXPECT_STREQ(s.ap_ssid, "lab-arm");
  char text[512];
  size_t n = settings_format(s, text, sizeof text);
  ASSERT_GT(n, 0u);
  Settings t;
  settings_defaults(&t, 0);
  EXPECT_EQ(settings_parse(&t, text, n), SettingsError::kOk);
  EXPECT_STREQ(t.ap_ssid, "lab-arm");
  EXPECT_STREQ(t.ap_pass, "correct horse");
  EXPECT_STREQ(t.sta_ssid, "lab");
  EXPECT_STREQ(t.sta_pass, "labpass99");
  EXPECT_STREQ(t.pin, "4711");
  EXPECT_STREQ(t.ota_pass, s.ota_pass);
  EXPECT_EQ(t.ap_channel, 11);
  EXPECT_EQ(settings_format(s, text, 10), 0u);
}

TEST(D1Wifi, StationFallsBackToAccessPointAndLedFollows) {
  WifiMachine w;
  w.begin(true, 0);
  EXPECT_EQ(w.tick(0, false), WifiMachine::kStartSta);
  EXPECT_EQ(w.tick(10000, false), WifiMachine::kNothing);
  EXPECT_EQ(w.tick(WifiMachine::kStaTimeoutMs, false), WifiMachine::kStartAp);
  w.ap_started(false, 20000);  // softAP failed: retried, never left open
  EXPECT_FALSE(w.up());
  EXPECT_FALSE(w.led_on(20000));
  EXPECT_EQ(w.tick(25000, false), WifiMachine::kRetryAp);
  w.ap_started(true, 25000);
  EXPECT_TRUE(w.up());
  EXPECT_NE(w.led_on(25000), w.led_on(25500));  // blinks with no client
  w.set_clients(1);
  EXPECT_TRUE(w.led_on(25000));
  EXPECT_TRUE(w.led_on(25500));

  WifiMachine s;
  s.begin(true, 0);
  s.tick(0, false);
  s.tick(3000, true);
  EXPECT_EQ(s.state(), WifiMachine::kStaUp);
  EXPECT_EQ(s.tick(60000, true), WifiMachine::kNothing);
  EXPECT_EQ(s.tick(70000, false), WifiMachine::kNothing);
  EXPECT_EQ(s.tick(60000 + WifiMachine::kStaTimeoutMs, false), WifiMachine::kStartAp);

  WifiMachine a;
  a.begin(false, 0);
  EXPECT_EQ(a.tick(0, false), WifiMachine::kStartAp);
}
