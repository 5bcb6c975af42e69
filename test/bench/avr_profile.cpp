// Where the cycles of one function go on the ATmega2560: runs an AVR ELF on simavr and, over
// calls of that function, counts cycles per instruction address and per function called.
//
// usage: avr_profile ELF SYMBOLS ENTRY FIRST LAST FLAT_OUT [SKIP_ADDR:BYTES ...]
//   SYMBOLS   lines "hexaddr name" (function starts, from avr-nm -n)
//   ENTRY     byte address of the function whose calls are profiled
//   FIRST..LAST  which of its calls (1-based) count
//   FLAT_OUT  written with "hexaddr cycles" per instruction address, summed over the kept calls
//   SKIP_ADDR:BYTES  data-space bytes (e.g. a statistics counter) that, if a call changes
//             any of them, drop that call from the figures (calls of another kind)
// Prints "calls N" then "cycles_per_call calls_per_call name" per function, inclusive of its
// callees (a function is on the stack from its first instruction until SP rises above it).
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <map>
#include <string>
#include <vector>

namespace {

constexpr uint32_t kWords = 1u << 17;  // ATmega2560 flash in words
constexpr int kMaxDepth = 64;

struct Skip {
  uint16_t addr, bytes;
};

uint16_t sp_of(const avr_t* avr) { return avr->data[0x5d] | (avr->data[0x5e] << 8); }

// Whether the instruction at pc is an `out` to SPL, SPH or SREG: avr-gcc moves SP by its high
// byte first, then SREG, then the low byte, so between them SP is neither the old nor the new
// one (and may seem above a caller's entry: its call would end there).
bool sp_in_flux(const avr_t* avr, uint32_t pc) {
  const uint16_t op = avr->flash[pc] | (avr->flash[pc + 1] << 8);
  if ((op & 0xF800) != 0xB800) return false;  // out A, Rr: 1011 1AAr rrrr AAAA
  const uint8_t a = (uint8_t)(((op >> 5) & 0x30) | (op & 0x0F));
  return a == 0x3D || a == 0x3E || a == 0x3F;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    fprintf(stderr, "usage: %s ELF SYMBOLS ENTRY FIRST LAST FLAT_OUT [ADDR:BYTES ...]\n", argv[0]);
    return 2;
  }
  elf_firmware_t fw;
  memset(&fw, 0, sizeof fw);
  if (elf_read_firmware(argv[1], &fw)) return 2;
  std::vector<int> fn_at(kWords, -1);
  std::vector<std::string> names;
  FILE* sf = fopen(argv[2], "r");
  if (!sf) return 2;
  char line[1024];
  while (fgets(line, sizeof line, sf)) {
    unsigned a;
    char nm[900];
    if (sscanf(line, "%x %899[^\n]", &a, nm) == 2 && (a >> 1) < kWords && fn_at[a >> 1] < 0) {
      fn_at[a >> 1] = (int)names.size();
      names.push_back(nm);
    }
  }
  fclose(sf);
  const uint32_t entry = strtoul(argv[3], nullptr, 0);
  const int first = atoi(argv[4]), last = atoi(argv[5]);
  std::vector<Skip> skips;
  for (int i = 7; i < argc; ++i) {
    unsigned a, n;
    if (sscanf(argv[i], "%x:%u", &a, &n) == 2) skips.push_back({(uint16_t)(a & 0xFFFF), (uint16_t)n});
  }
  avr_t* avr = avr_make_mcu_by_name("atmega2560");
  if (!avr) return 2;
  avr_init(avr);
  avr->frequency = 16000000;
  avr_load_firmware(avr, &fw);
  avr->log = 0;

  std::vector<uint64_t> flat(kWords), flat_call(kWords);
  std::vector<uint64_t> incl(names.size()), calls(names.size()), incl_call(names.size()),
      calls_call(names.size());
  std::vector<uint8_t> before;
  int seen = 0, kept = 0, depth = 0;
  bool in = false;
  int stk_fn[kMaxDepth];
  uint16_t stk_sp[kMaxDepth];
  avr_cycle_count_t stk_cyc[kMaxDepth];
  for (;;) {
    const uint32_t pc = avr->pc;
    const uint16_t sp = sp_of(avr);
    if (!in && pc == entry && ++seen >= first && seen <= last) {
      in = true;
      depth = 0;
      std::fill(flat_call.begin(), flat_call.end(), 0);
      std::fill(incl_call.begin(), incl_call.end(), 0);
      std::fill(calls_call.begin(), calls_call.end(), 0);
      before.clear();
      for (const Skip& s : skips) before.insert(before.end(), avr->data + s.addr, avr->data + s.addr + s.bytes);
    }
    if (in) {
      while (depth > 0 && sp > stk_sp[depth - 1] && !sp_in_flux(avr, pc)) {
        --depth;
        incl_call[stk_fn[depth]] += avr->cycle - stk_cyc[depth];
      }
      const int f = fn_at[(pc >> 1) % kWords];
      if (f >= 0 && depth < kMaxDepth) {
        stk_fn[depth] = f;
        stk_sp[depth] = sp;
        stk_cyc[depth] = avr->cycle;
        ++depth;
        ++calls_call[f];
      }
      if (depth == 0) {  // the profiled call returned
        in = false;
        std::vector<uint8_t> after;
        for (const Skip& s : skips) after.insert(after.end(), avr->data + s.addr, avr->data + s.addr + s.bytes);
        if (after == before) {
          ++kept;
          for (uint32_t i = 0; i < kWords; ++i) flat[i] += flat_call[i];
          for (size_t i = 0; i < names.size(); ++i) incl[i] += incl_call[i], calls[i] += calls_call[i];
        }
        if (seen >= last) break;
      }
    }
    const avr_cycle_count_t c0 = avr->cycle;
    const int state = avr_run(avr);
    if (in) flat_call[(pc >> 1) % kWords] += avr->cycle - c0;
    if (state == cpu_Done || state == cpu_Crashed) break;
  }
  FILE* out = fopen(argv[6], "w");
  if (!out) return 2;
  for (uint32_t i = 0; i < kWords; ++i)
    if (flat[i]) fprintf(out, "%x %llu\n", i * 2, (unsigned long long)flat[i]);
  fclose(out);
  printf("calls %d\n", kept);
  for (size_t i = 0; i < names.size(); ++i)
    if (calls[i] && kept)
      printf("%.0f %.2f %s\n", (double)incl[i] / kept, (double)calls[i] / kept, names[i].c_str());
  return 0;
}
