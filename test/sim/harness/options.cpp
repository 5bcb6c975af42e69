// Command-line options of redarm-sim and the check that the firmware is an AVR ELF.
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim.h"

namespace vr {

static int usage(const char* why) {
  if (why) fprintf(stderr, "redarm-sim: %s\n", why);
  fprintf(stderr,
          "usage: redarm-sim [options] FIRMWARE.elf\n"
          "  --fast                run as fast as possible (default: paced to the wall clock)\n"
          "  --gdb PORT            gdb stub on PORT (--gdb-wait: start halted)\n"
          "  --trace FILE|unix:PATH  JSON-lines trace to a file or a listening unix socket\n"
          "  --control PATH        unix socket for live commands (servo ..., reset, stats, quit)\n"
          "  --inject 'T_S CMD'    run CMD at simulated time T_S (repeatable)\n"
          "  --script FILE         lines of 'T_S CMD' ('#' comments)\n"
          "  --servo-ids LIST      ids of the bus's servos (default 1,2,3,4)\n"
          "  --arm FILE            arm description for the FT90M calibration (config/arm.json)\n"
          "  --eeprom FILE         EEPROM image loaded at start and saved at exit\n"
          "  --link-usb PATH, --link-wifi PATH  symlinks to the ptys\n"
          "  --profile NAME=ADDR,...  time these functions (byte addresses, from avr-nm)\n"
          "  --stop-after T_S      exit after T_S simulated seconds\n"
          "  --halt-stays          after a crash or halt stay halted (default: report, reset)\n"
          "  --exact-timers        keep simulating Timers 2-5 even when nothing observes them\n"
          "  --joint-hz HZ         joint trace sampling rate (default 100)\n"
          "  -v                    more simavr logging\n");
  return 2;
}

bool check_elf(const char* path, char* err, int errlen) {
  FILE* f = fopen(path, "rb");
  if (!f) {
    snprintf(err, errlen, "%s: %s (build it with `make firmware`)", path, strerror(errno));
    return false;
  }
  unsigned char h[20] = {0};
  size_t n = fread(h, 1, sizeof(h), f);
  fclose(f);
  if (n < 20 || memcmp(h, "\177ELF", 4) != 0) {
    snprintf(err, errlen, "%s: not an ELF file", path);
    return false;
  }
  if (h[4] != 1 || (h[18] | (h[19] << 8)) != 83) {
    snprintf(err, errlen, "%s: not an AVR ELF (machine %u)", path, h[18] | (h[19] << 8));
    return false;
  }
  return true;
}

int parse_args(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; i++) {
    const char* a = argv[i];
    auto val = [&](void) -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    char err[300];
    if (!strcmp(a, "--fast")) o.fast = true;
    else if (!strcmp(a, "--gdb")) { const char* v = val(); if (!v) return usage("--gdb wants a port"); o.gdb_port = atoi(v); }
    else if (!strcmp(a, "--gdb-wait")) o.gdb_wait = true;
    else if (!strcmp(a, "--trace")) { if (!(o.trace = val())) return usage("--trace wants a path"); }
    else if (!strcmp(a, "--control")) { if (!(o.control = val())) return usage("--control wants a path"); }
    else if (!strcmp(a, "--script")) { if (!(o.script = val())) return usage("--script wants a file"); }
    else if (!strcmp(a, "--servo-ids")) { if (!(o.servo_ids = val())) return usage("--servo-ids wants a list"); }
    else if (!strcmp(a, "--arm")) { if (!(o.arm = val())) return usage("--arm wants a file"); }
    else if (!strcmp(a, "--eeprom")) { if (!(o.eeprom = val())) return usage("--eeprom wants a file"); }
    else if (!strcmp(a, "--link-usb")) { if (!(o.link_usb = val())) return usage("--link-usb wants a path"); }
    else if (!strcmp(a, "--link-wifi")) { if (!(o.link_wifi = val())) return usage("--link-wifi wants a path"); }
    else if (!strcmp(a, "--profile")) { if (!(o.profile = val())) return usage("--profile wants NAME=ADDR"); }
    else if (!strcmp(a, "--stop-after")) { const char* v = val(); if (!v) return usage("--stop-after wants seconds"); o.stop_after_s = atof(v); }
    else if (!strcmp(a, "--halt-stays")) o.halt_stays = true;
    else if (!strcmp(a, "--exact-timers")) o.exact_timers = true;
    else if (!strcmp(a, "--joint-hz")) {
      const char* v = val();
      if (!v || !(atof(v) >= 1 && atof(v) <= 100000)) return usage("--joint-hz wants 1..100000");
      o.joint_hz = atof(v);
    }
    else if (!strcmp(a, "--inject")) {
      const char* v = val();
      if (!v) return usage("--inject wants 'T_S command'");
      if (!control_schedule(g_sim, v, err, sizeof(err))) return usage(err);
    } else if (!strcmp(a, "-v")) o.verbose++;
    else if (!strcmp(a, "-h") || !strcmp(a, "--help")) { usage(nullptr); return 1; }
    else if (a[0] == '-') { snprintf(err, sizeof(err), "unknown option %s", a); return usage(err); }
    else if (o.elf) return usage("more than one firmware given");
    else o.elf = a;
  }
  if (!o.elf) return usage("no firmware given");
  return 0;
}

}  // namespace vr
