// Fixed limits of the D1 service: every buffer is sized here, so heap use is known at build time.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace redarm {
namespace d1 {

// docs/protocol.json "line_max" (counts the '\n'); test_d1_core checks the two agree.
constexpr size_t kLineMax = 96;
// docs/websocket.md 4.1: 4 WebSocket clients on the D1 (about 40 KB heap free with Wi-Fi up;
// each async client costs ~3 KB of TCP buffers plus its message queue).
constexpr uint8_t kMaxClients = 4;
constexpr size_t kMegaLineCut = 256;     // bytes of one Mega line pushed to clients
constexpr size_t kFrameHardMax = 4096;   // bigger frames: close 1009
constexpr size_t kTxQueueBytes = 1024;   // lines held for the Mega's UART, written whole
constexpr size_t kOutFrameMax = 1800;    // one outgoing frame: hello with a 256-byte status line escaped twice
constexpr uint8_t kAwaitMax = 64;
// Control messages are never dropped: when a client's async queue is full they wait here
// (per client) and go first once it drains; a full backlog means the client is stalled.
constexpr uint8_t kBacklogFrames = 3;
constexpr size_t kBacklogBytes = 256;        // unanswered lines remembered (4.6)

constexpr uint32_t kPingMs = 5000;
constexpr uint32_t kTimeoutMs = 15000;
constexpr uint32_t kStatusMs = 200;
constexpr uint32_t kStallMs = 2000;
constexpr uint32_t kLinkLineMs = 5000;   // M2700 repeat (the kernel's LED times out at 15 s)
constexpr uint32_t kSilentMs = 3000;     // no Mega byte for this long although polled: silent
constexpr uint32_t kNoisyBytesPerS = 64; // non-text bytes within one second: noisy

// Flood bucket: smaller than the host's 50/50 (the D1 queue holds ~8 messages).
constexpr uint16_t kBucketFrames = 20;
constexpr uint16_t kRefillPerS = 20;
constexpr uint16_t kRejectsToClose = 200;
constexpr uint32_t kPinTryMs = 1000;

}  // namespace d1
}  // namespace redarm
