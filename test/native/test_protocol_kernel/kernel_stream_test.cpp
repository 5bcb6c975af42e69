// Numbered lines, resends, real-time bytes, noise and over-long lines, on the whole kernel.
#include <string>

#include "board/native/fake_board.h"
#include "kernel_sim.h"

using ktest::KernelSim;
using ktest::kPortUsb;
using ktest::kPortWifi;

TEST(KernelStream, NumberedLinesAndResend) {
  KernelSim k;
  EXPECT_EQ(KernelSim::reply(k.send("M110 N0")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(1, "G4 P0"))), "ok");
  // Out of sequence: not executed, the host is told to send 2.
  std::string r = KernelSim::reply(k.send(KernelSim::numbered(3, "G4 P0")));
  EXPECT_EQ(r.substr(0, 17), "error:6 resend:2 ") << r;
  // Corrupted checksum.
  std::string bad = KernelSim::numbered(2, "G4 P0");
  bad[bad.size() - 1] = bad[bad.size() - 1] == '1' ? '2' : '1';
  r = KernelSim::reply(k.send(bad));
  EXPECT_EQ(r.substr(0, 17), "error:5 resend:2 ") << r;
  // No checksum.
  r = KernelSim::reply(k.send("N2 G4 P0"));
  EXPECT_EQ(r.substr(0, 17), "error:7 resend:2 ") << r;
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(2, "G4 P0"))), "ok");
  // N<n> M110 resets the count whatever it was.
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(100, "M110"))), "ok");
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(101, "G4 P0"))), "ok");
}

TEST(KernelStream, InNumberedModeABangInsideALineIsCorruptionNotStop) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send(KernelSim::numbered(1, "M110"))), "ok");
  std::string line = KernelSim::numbered(2, "G4 P0");
  line[2] = '!';  // the space after N2, one bit flipped
  std::string r = KernelSim::reply(k.send(line));
  EXPECT_EQ(r.substr(0, 17), "error:4 resend:2 ") << r;
  std::string status = k.send("M114");
  EXPECT_EQ(k.take(kPortUsb).find("@stop"), std::string::npos);
  // Between lines it still stops.
  redarm::fake::inject(kPortUsb, "!");
  k.run_ms(5);
  EXPECT_NE(k.take(kPortUsb).find("@stop reason:stop"), std::string::npos);
}

TEST(KernelStream, StatusAndStopBytesActAtOnceEvenWithAFullQueue) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M17")), "ok");
  // Fill the queue with slow moves (and more), without waiting for replies.
  for (int i = 0; i < 60; ++i) {
    redarm::fake::inject(kPortUsb, i % 2 ? "G0 A80 F100\n" : "G0 A-80\n");
    k.run_ms(2);
  }
  k.take(kPortUsb);
  redarm::fake::inject(kPortUsb, "?");
  k.run_ms(2);
  std::string s = k.take(kPortUsb);
  EXPECT_NE(s.find("@status state:moving"), std::string::npos) << s;
  EXPECT_NE(s.find(" Q:0"), std::string::npos) << s;
  redarm::fake::inject(kPortUsb, "!");
  k.run_ms(20);
  s = k.take(kPortUsb);
  EXPECT_NE(s.find("@stop reason:stop"), std::string::npos) << s;
  // The held line and those behind it are refused, never executed.
  k.run_ms(200);
  s += k.take(kPortUsb);
  EXPECT_NE(s.find("error:16"), std::string::npos) << s;
  float a = k.servo_deg(1);
  k.run_ms(500);
  EXPECT_NEAR(k.servo_deg(1), a, 1.0);  // stopped: holds where it was
  EXPECT_EQ(KernelSim::reply(k.send("G0 A0")).substr(0, 9), "error:16 ");
  EXPECT_EQ(KernelSim::reply(k.send("M999")), "ok");
  EXPECT_EQ(KernelSim::reply(k.send("G0 A0")), "ok");
}

TEST(KernelStream, NoiseAndOverlongLinesGetOneErrorEachAndTheKernelCarriesOn) {
  KernelSim k;
  k.take(kPortWifi);
  std::string noise;
  for (int i = 0; i < 200; ++i) noise.push_back((char)(0x80 | (i * 37)));
  noise += "\n";
  redarm::fake::inject(kPortWifi, noise.c_str(), (uint16_t)noise.size());
  k.run_ms(10);
  std::string out = k.take(kPortWifi);
  EXPECT_EQ(out, "error:4 bad character\n");
  std::string longline(400, 'G');
  longline += "\n";
  for (size_t off = 0; off < longline.size(); off += 100) {
    redarm::fake::inject(kPortWifi, longline.c_str() + off,
                         (uint16_t)std::min<size_t>(100, longline.size() - off));
    k.run_ms(2);
  }
  k.run_ms(5);
  EXPECT_EQ(k.take(kPortWifi), "error:3 line too long\n");
  EXPECT_EQ(KernelSim::reply(k.send("M115", kPortWifi)), "ok");
}

TEST(KernelStream, RandomBytesNeverHangTheKernel) {
  KernelSim k;
  uint32_t seed = 12345;
  for (int round = 0; round < 200; ++round) {
    char buf[64];
    for (char& c : buf) {
      seed = seed * 1103515245u + 12345u;
      c = (char)(seed >> 16);
    }
    redarm::fake::inject(round % 2 ? kPortUsb : kPortWifi, buf, sizeof(buf));
    k.run_ms(3);
  }
  k.run_ms(50);
  k.take(kPortUsb);
  redarm::fake::inject(kPortUsb, "\n");  // end whatever line the noise left open
  k.run_ms(10);
  k.take(kPortUsb);
  std::string out = k.send("M115");
  EXPECT_EQ(KernelSim::reply(out), "ok") << out;
}

// Bytes lost to a full receive ring damage the line they belonged to, not the line the loop
// happens to read when it learns of the loss (an intact one, up to 255 bytes earlier).
TEST(KernelStream, AnOverrunIsChargedToTheLineThatLostBytes) {
  KernelSim k;
  k.take(kPortUsb);
  std::string burst;
  for (int i = 0; i < 63; ++i) burst += "G90\n";  // 252 bytes: all fit
  burst += "G4 P1\n";                             // "G4 " fits, "P1\n" is lost
  EXPECT_EQ(redarm::fake::inject(kPortUsb, burst.c_str(), (uint16_t)burst.size()), 255);
  k.run_ms(50);
  std::string got = k.take(kPortUsb);
  std::string all_ok;
  for (int i = 0; i < 63; ++i) all_ok += "ok\n";
  EXPECT_EQ(got, all_ok);
  redarm::fake::inject(kPortUsb, "\n");  // ends the damaged line
  k.run_ms(5);
  EXPECT_EQ(KernelSim::reply(k.take(kPortUsb)), "error:25 input overflow");
  EXPECT_EQ(KernelSim::reply(k.send("G90")), "ok");  // the next line recovers
}

// "M110 N0", unnumbered as hosts send it, starts the numbered stream: a damaged N1 is resent.
TEST(KernelStream, UnnumberedM110StartsTheNumberedStream) {
  KernelSim k;
  ASSERT_EQ(KernelSim::reply(k.send("M110 N0")), "ok");
  std::string line = KernelSim::numbered(1, "G4 P0");
  line[4] = (char)0xB7;  // noise on the wire
  std::string r = KernelSim::reply(k.send(line));
  EXPECT_EQ(r.substr(0, 17), "error:4 resend:1 ") << r;
  EXPECT_EQ(KernelSim::reply(k.send(KernelSim::numbered(1, "G4 P0"))), "ok");
}
