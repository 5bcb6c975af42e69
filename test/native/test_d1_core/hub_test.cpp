// Hub scenarios: control and take-over, routing with seq, own-line replies, eviction, floods.
#include <gtest/gtest.h>

#include <string>

#include "core/hub.h"
#include "core/json_lite.h"
#include "fakes.h"

using namespace redarm::d1;

namespace {

struct Rig {
  d1test::FakeWs ws;
  d1test::FakeUart uart;
  Hub hub{ws, uart};
  uint32_t now = 1000;
  void text(uint32_t id, const std::string& s) { hub.on_text(id, s.data(), s.size(), now); }
  void mega(const std::string& s) { hub.on_mega_bytes((const uint8_t*)s.data(), s.size(), now); }
  void run_ms(uint32_t ms, uint32_t step = 10) {
    for (uint32_t t = 0; t < ms; t += step) { now += step; hub.tick(now); }
  }
  // Answers every line the Mega got with ok, like the kernel.
  void mega_answers() {
    size_t lines = 0;
    for (char c : uart.out) lines += c == '\n';
    uart.out.clear();
    for (size_t i = 0; i < lines; i++) mega("ok\n");
  }
};

}  // namespace

TEST(D1Hub, FirstClientControlsOthersObserveTakeAndRelease) {
  Rig r;
  ASSERT_TRUE(r.hub.on_connect(1, r.now));
  ASSERT_TRUE(r.hub.on_connect(2, r.now));
  EXPECT_NE(r.ws.frames[1][0].find("\"type\":\"hello\""), std::string::npos);
  EXPECT_NE(r.ws.frames[1][0].find("\"bridge\":\"d1\""), std::string::npos);
  EXPECT_NE(r.ws.frames[1][0].find("\"role\":\"control\""), std::string::npos);
  EXPECT_NE(r.ws.frames[2][0].find("\"role\":\"observe\""), std::string::npos);
  EXPECT_NE(r.ws.frames[2][0].find("\"line_max\":96"), std::string::npos);
  EXPECT_EQ(r.hub.controller(), 1u);

  r.text(2, "G0 X200 Y100");
  EXPECT_NE(r.ws.last(2).find("\"code\":\"not_controller\""), std::string::npos);
  EXPECT_EQ(r.uart.out.find("G0"), std::string::npos);  // nothing reached the Mega

  r.text(2, "{\"type\":\"take\"}");
  EXPECT_EQ(r.hub.controller(), 2u);
  EXPECT_NE(r.ws.last(1).find("{\"type\":\"role\",\"role\":\"observe\",\"controller\":2,\"clients\":2}"), std::string::npos);
  r.text(2, "G0 X200 Y100");
  EXPECT_NE(r.uart.out.find("G0 X200 Y100\n"), std::string::npos);
  EXPECT_EQ(r.ws.last(1), "{\"type\":\"tx\",\"client\":2,\"line\":\"G0 X200 Y100\"}");

  r.text(1, "!");  // an observer may always stop
  EXPECT_NE(r.uart.out.find('!'), std::string::npos);
  EXPECT_EQ(r.ws.last(2), "{\"type\":\"tx\",\"client\":1,\"line\":\"!\"}");

  r.text(2, "{\"type\":\"release\"}");
  EXPECT_EQ(r.hub.controller(), 0u);
  r.text(1, "M17");
  EXPECT_NE(r.ws.last(1).find("control is free"), std::string::npos);
}

TEST(D1Hub, MegaLinesGoToEveryClientWithSeqAndOwnRepliesAreSwallowed) {
  Rig r;
  r.hub.set_wifi_up(true, r.now);
  r.hub.tick(r.now);  // a bare line end, then M2700 S1 C0, go out
  EXPECT_EQ(r.uart.out, "\nM2700 S1 C0\n");
  r.mega_answers();   // their oks are swallowed
  EXPECT_EQ(r.hub.seq(), 0u);
  r.hub.on_connect(1, r.now);
  r.hub.on_connect(2, r.now);
  r.hub.tick(r.now);
  EXPECT_NE(r.uart.out.find("M2700 S2 C2\n"), std::string::npos);
  r.text(1, "M17");
  r.mega_answers();  // ok for M2700 (swallowed) then ok for M17 (pushed)
  r.mega("@status state:idle X:350.00\n");
  EXPECT_EQ(r.hub.seq(), 2u);
  EXPECT_EQ(r.hub.stats().swallowed, 3u);  // the line end, M2700 S1 C0 and M2700 S2 C2
  for (uint32_t id : {1u, 2u}) {
    EXPECT_EQ(r.ws.count(id, "1 ok"), 1) << id;
    EXPECT_EQ(r.ws.last(id), "2 @status state:idle X:350.00");
  }
  // A reconnecting client learns where the stream stands and the last status.
  r.hub.on_disconnect(2, r.now);
  r.hub.on_connect(3, r.now);
  EXPECT_NE(r.ws.frames[3][0].find("\"seq\":2"), std::string::npos);
  EXPECT_NE(r.ws.frames[3][0].find("\"status\":\"@status state:idle X:350.00\""), std::string::npos);
  // Noise is escaped, never raw.
  r.mega(std::string("a\\b\x01\xFF\n", 6));
  EXPECT_EQ(r.ws.last(1), "3 a\\\\b\\x01\\xFF");
}

TEST(D1Hub, BootClearsAwaitingSoNoClientReplyIsSwallowed) {
  Rig r;
  r.hub.set_wifi_up(true, r.now);
  r.hub.on_connect(1, r.now);
  r.hub.tick(r.now);          // the line end and M2700 awaiting their replies
  EXPECT_EQ(r.hub.awaiting(), 2u);
  r.mega("@boot redarm\n");   // the Mega reset: that reply will never come
  EXPECT_EQ(r.hub.awaiting(), 0u);
  r.uart.out.clear();
  r.text(1, "M17");
  r.mega("ok\n");
  EXPECT_EQ(r.ws.last(1), "2 ok");
}

TEST(D1Hub, RejectsBinaryTooLongBadControlAndHugeFrames) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.hub.on_binary(1, r.now);
  EXPECT_NE(r.ws.last(1).find("\"code\":\"binary\""), std::string::npos);
  r.text(1, std::string(200, 'G'));
  EXPECT_NE(r.ws.last(1).find("\"code\":\"too_long\""), std::string::npos);
  EXPECT_NE(r.ws.last(1).find("\"line\":\"" + std::string(64, 'G') + "\"}"), std::string::npos);
  r.text(1, "{\"type\":");
  EXPECT_NE(r.ws.last(1).find("\"code\":\"bad_control\""), std::string::npos);
  r.text(1, "{\"type\":\"dance\"}");
  EXPECT_NE(r.ws.last(1).find("\"code\":\"bad_control\""), std::string::npos);
  r.text(1, "{\"type\":\"ping\",\"id\":\"a\\\"b\"}");
  EXPECT_EQ(r.ws.last(1), "{\"type\":\"pong\",\"id\":\"a\\\"b\"}");
  r.text(1, "{\"type\":\"ping\",\"id\":42}");
  EXPECT_EQ(r.ws.last(1), "{\"type\":\"pong\",\"id\":42}");
  std::string piece(1400, 'x');
  r.hub.on_partial(1, false, piece.data(), piece.size(), 3000, r.now);
  EXPECT_NE(r.ws.last(1).find("\"code\":\"too_long\""), std::string::npos);
  EXPECT_EQ(r.uart.out.find('x'), std::string::npos);  // no half line reached the Mega
  r.hub.on_partial(1, false, piece.data(), piece.size(), 100000, r.now);
  EXPECT_EQ(r.ws.closed[1], 1009);
  EXPECT_EQ(r.hub.clients(), 0u);
}

TEST(D1Hub, FloodIsLimitedButStopIsNot) {
  Rig r;
  r.hub.on_connect(1, r.now);
  int accepted = 0;
  for (int i = 0; i < 100; i++) {
    size_t before = r.hub.stats().lines_to_mega;
    r.text(1, "G4 P0");
    accepted += r.hub.stats().lines_to_mega > before;
    r.mega_answers();
  }
  EXPECT_EQ(accepted, kBucketFrames);
  EXPECT_GT(r.ws.count(1, "\"code\":\"flood\""), 70);
  r.uart.out.clear();
  r.text(1, "!");
  EXPECT_EQ(r.uart.out, "!");
  r.now += 1000;  // the bucket refills at 20 frames/s
  r.text(1, "G4 P0");
  EXPECT_EQ(r.hub.stats().lines_to_mega, (uint32_t)kBucketFrames + 1);
  for (int i = 0; i < 300 && r.hub.clients(); i++) r.text(1, "G4 P0");
  EXPECT_EQ(r.ws.closed[1], 4002);
  EXPECT_NE(r.ws.last(1).find("\"type\":\"bye\",\"code\":\"flood\""), std::string::npos);
}

TEST(D1Hub, CapRefusesTheFifthClientWith1013) {
  Rig r;
  for (uint32_t id = 1; id <= kMaxClients; id++) EXPECT_TRUE(r.hub.on_connect(id, r.now));
  EXPECT_FALSE(r.hub.on_connect(99, r.now));
  EXPECT_EQ(r.ws.closed[99], 1013);
  EXPECT_NE(r.ws.last(99).find("\"code\":\"full\""), std::string::npos);
  EXPECT_EQ(r.hub.clients(), kMaxClients);
  r.hub.on_disconnect(99, r.now);  // the refused one's close event changes nothing
  EXPECT_EQ(r.hub.clients(), kMaxClients);
}

TEST(D1Hub, SilentClientsTimeOutStalledOnesAreEvicted) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.hub.on_connect(2, r.now);
  r.run_ms(5010);
  EXPECT_GE(r.ws.count(1, "\"type\":\"ping\""), 1);
  // Client 2 answers pings but reads nothing: its queue fills.
  r.ws.cap[2] = 0;
  for (int i = 0; i < 2200; i += 10) {
    r.mega("@status state:idle\n");
    r.text(2, "{\"type\":\"pong\",\"id\":1}");
    r.text(1, "{\"type\":\"pong\",\"id\":1}");
    r.now += 10;
    r.hub.tick(r.now);
  }
  EXPECT_EQ(r.ws.closed[2], 4001);
  EXPECT_EQ(r.hub.clients(), 1u);
  // Client 1 goes quiet.
  r.run_ms(15100, 100);
  EXPECT_EQ(r.ws.closed[1], 4000);
  EXPECT_NE(r.ws.last(1).find("\"code\":\"timeout\""), std::string::npos);
  EXPECT_EQ(r.hub.clients(), 0u);
}

TEST(D1Hub, SlowClientSeesDroppedWarningAndSeqGap) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.mega("@boot\n");  // link up first: a control message a client cannot take evicts it
  r.ws.cap[1] = 0;
  r.mega("a\nb\nc\n");
  r.ws.cap.erase(1);
  r.mega("d\n");
  auto& f = r.ws.frames[1];
  ASSERT_GE(f.size(), 2u);
  EXPECT_NE(f[f.size() - 2].find("\"code\":\"dropped\",\"count\":3"), std::string::npos);
  EXPECT_EQ(f.back(), "5 d");
}

TEST(D1Hub, MegaLinkStatesSilentNoisyUp) {
  Rig r;
  r.hub.on_connect(1, r.now);
  EXPECT_EQ(r.hub.mega_state(), MegaState::kSilent);
  r.mega("@boot\n");
  EXPECT_EQ(r.hub.mega_state(), MegaState::kUp);
  r.run_ms(3100);  // polled with '?' every 200 ms, no answer
  EXPECT_EQ(r.hub.mega_state(), MegaState::kSilent);
  EXPECT_GE(r.ws.count(1, "\"type\":\"mega\",\"state\":\"silent\""), 1);
  std::string noise(100, '\x00');
  r.mega(noise);
  EXPECT_EQ(r.hub.mega_state(), MegaState::kNoisy);
  r.run_ms(1010);
  r.mega("@status state:idle\n");
  r.run_ms(1010);
  EXPECT_EQ(r.hub.mega_state(), MegaState::kUp);
}

TEST(D1Hub, StatusPollOnlyWithClients) {
  Rig r;
  r.run_ms(1000);
  EXPECT_EQ(r.uart.out.find('?'), std::string::npos);
  r.hub.on_connect(1, r.now);
  r.uart.out.clear();
  r.run_ms(1000);
  size_t polls = 0;
  for (char c : r.uart.out) polls += c == '?';
  EXPECT_GE(polls, 4u);
  EXPECT_LE(polls, 6u);
}

TEST(D1Hub, PinGuardsTakeOneTryPerSecond) {
  Rig r;
  r.hub.set_pin("4711");
  r.hub.on_connect(1, r.now);
  EXPECT_EQ(r.hub.controller(), 0u);  // with a PIN nobody gets control by connecting
  r.text(1, "{\"type\":\"take\",\"pin\":\"0000\"}");
  EXPECT_NE(r.ws.last(1).find("wrong or missing PIN"), std::string::npos);
  r.text(1, "{\"type\":\"take\",\"pin\":\"4711\"}");
  EXPECT_NE(r.ws.last(1).find("one PIN attempt per second"), std::string::npos);
  r.now += 1000;
  r.text(1, "{\"type\":\"take\",\"pin\":\"4711\"}");
  EXPECT_EQ(r.hub.controller(), 1u);
}

TEST(D1Hub, QueueFullWhenTheUartIsStuck) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.uart.room = 0;  // UART FIFO full: the loop keeps running, lines wait whole
  int full = 0;
  for (int i = 0; i < 15; i++) {
    r.text(1, std::string(90, 'G'));
    full += r.ws.last(1).find("queue_full") != std::string::npos;
  }
  EXPECT_EQ(full, 15 - (int)(kTxQueueBytes / 91));
  r.uart.room = 1 << 20;
  r.hub.tick(r.now);
  size_t whole = 0, pos = 0;
  std::string g = std::string(90, 'G') + "\n";
  while ((pos = r.uart.out.find(g, pos)) != std::string::npos) { whole++; pos += g.size(); }
  EXPECT_EQ(whole, kTxQueueBytes / 91);  // every accepted line reached the UART whole
}

TEST(D1Hub, ControlMessagesWaitInTheBacklogInOrderNeverDropped) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.hub.on_connect(2, r.now);
  r.mega("@boot\n");
  r.ws.cap[2] = 0;                 // client 2's async queue is full for a moment
  r.text(1, "M17");                // tx echo -> backlog of 2
  r.mega("ok\n");                  // a Mega line -> dropped for 2
  r.text(1, "{\"type\":\"release\"}");  // role -> backlog
  EXPECT_EQ(r.hub.clients(), 2u);
  r.ws.cap.erase(2);               // it drains
  r.run_ms(20);
  auto& f = r.ws.frames[2];
  ASSERT_GE(f.size(), 3u);
  EXPECT_EQ(f[f.size() - 3], "{\"type\":\"tx\",\"client\":1,\"line\":\"M17\"}");
  EXPECT_NE(f[f.size() - 2].find("\"type\":\"role\""), std::string::npos);
  EXPECT_NE(f.back().find("\"code\":\"dropped\",\"count\":1"), std::string::npos);
  r.run_ms(3000);
  EXPECT_EQ(r.ws.closed.count(2), 0u);  // drained in time: not stalled
}

TEST(D1Hub, ResettingMegaMidLineAndVanishingClient) {
  Rig r;
  r.hub.on_connect(1, r.now);
  r.text(1, "M17");
  r.mega("o");                     // the Mega resets mid-reply
  r.mega(std::string("\x00\xF0\xFF", 3));
  r.mega("\n@boot redarm v1\n");
  r.mega("ok\n");                  // not swallowed, not matched to M17's lost reply wrongly
  EXPECT_EQ(r.ws.last(1), std::to_string(r.hub.seq()) + " ok");
  // A browser that vanishes mid-message: the first piece arrived, then the socket closed.
  r.uart.out.clear();
  std::string piece(700, 'G');
  r.hub.on_partial(1, false, piece.data(), piece.size(), 2000, r.now);
  r.hub.on_disconnect(1, r.now);
  r.hub.tick(r.now);
  EXPECT_EQ(r.uart.out.find('G'), std::string::npos);
  EXPECT_EQ(r.hub.clients(), 0u);
  EXPECT_TRUE(r.hub.on_connect(2, r.now));  // and a new one is served
  EXPECT_EQ(r.hub.controller(), 2u);
}

TEST(D1Hub, HelloHasEveryFieldOfWebsocketMdAndMegaHearsLeaves) {
  Rig r;
  r.hub.set_wifi_up(true, r.now);
  r.hub.on_connect(1, r.now);
  const std::string hello = r.ws.frames[1][0];
  for (const char* key : {"type", "proto", "version", "bridge", "client", "role", "controller", "clients",
                          "max_clients", "line_max", "seq", "mega", "mega_text", "ping_ms", "timeout_ms",
                          "status_ms", "pin", "status"}) {
    EXPECT_NE(hello.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  }
  EXPECT_NE(hello.find("\"proto\":\"redarm-ws\",\"version\":1"), std::string::npos);
  EXPECT_NE(hello.find("\"status_ms\":200"), std::string::npos);
  r.hub.tick(r.now);
  EXPECT_NE(r.uart.out.find("M2700 S2 C1\n"), std::string::npos);
  r.hub.on_disconnect(1, r.now);
  r.hub.tick(r.now);
  EXPECT_NE(r.uart.out.find("M2700 S1 C0\n"), std::string::npos);  // at once, not after 5 s
  r.hub.set_wifi_up(false, r.now);
  r.hub.tick(r.now);
  EXPECT_NE(r.uart.out.find("M2700 S0 C0\n"), std::string::npos);
}

TEST(D1Hub, HelloStaysValidJsonWithTheWorstStatusLine) {
  Rig r;
  std::string status = "@status " + std::string(300, '\x01') + "\n";  // cut at 256, all escaped
  r.mega(status);
  r.hub.on_connect(1, r.now);
  const std::string hello = r.ws.frames[1][0];
  EXPECT_TRUE(json_is_object(hello.data(), hello.size())) << hello.size();
  EXPECT_NE(hello.find("\"status\":\"@status \\\\x01"), std::string::npos);
  EXPECT_TRUE(r.hub.on_connect(1, r.now));  // a repeated connect event: no second slot
  EXPECT_EQ(r.hub.clients(), 1u);
  EXPECT_EQ(r.ws.closed.count(1), 0u);
}


TEST(D1Hub, TheBootLogsNoiseIsClosedAsALineOfItsOwnBeforeTheFirstLine) {
  // The Mega saw the ESP8266's 74880-baud boot log as bytes without a line end: the hub's
  // first byte ends that line, so its error:4 is swallowed and the M2700 after it is whole.
  Rig r;
  r.hub.set_wifi_up(true, r.now);
  r.hub.tick(r.now);
  ASSERT_EQ(r.uart.out.substr(0, 1), "\n");
  r.uart.out.clear();
  r.mega("error:4 bad character\n");  // the noise's line
  r.mega("ok\n");                     // M2700's
  EXPECT_EQ(r.hub.seq(), 0u);          // neither reached the clients' stream
  EXPECT_EQ(r.hub.stats().swallowed, 2u);
  r.run_ms(100);
  EXPECT_EQ(r.uart.out.find('\n'), std::string::npos);  // once only: nothing more before 5 s
}
