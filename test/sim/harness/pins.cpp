// Pins: the four LEDs, the FT90M pulse widths on D11/D12 (Z stage, gripper), bench markers.
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <avr_ioport.h>
#include <avr_timer.h>
#include <sim_io.h>

#include "sim.h"

namespace vr {

// FT90M calibration (config/arm.json z_axis and gripper); read by pins_load_arm().
static double z_min_mm = 0, z_max_mm = 60, z_us_min = 1000, z_us_max = 2000;
static double grip_closed_us = 1100, grip_open_us = 1900;

struct Led {
  char port;
  int bit;
  const char* name;
  int value;
};
static Led g_leds[] = {{'A', 0, "motors", -1}, {'A', 1, "wifi", -1}, {'A', 2, "fault", -1},
                       {'B', 7, "heartbeat", -1}};

struct PwmPin {
  int bit;  // on port B
  const char* name;
  uint64_t rise = 0, last_rise = 0;
  double width_us = 0, period_us = 0;
  double reported_us = -1;
  bool active = false;
};
static PwmPin g_pwm[2] = {{5, "z"}, {6, "gripper"}};

struct MarkStats {
  uint64_t start, count, total, min, max;
};
static MarkStats g_marks[256];
static uint8_t g_mark_open = 0;

static double num_after(const char* text, const char* section, const char* key, double dflt) {
  const char* s = section ? strstr(text, section) : text;
  if (!s) return dflt;
  const char* k = strstr(s, key);
  if (!k) return dflt;
  const char* colon = strchr(k, ':');
  return colon ? strtod(colon + 1, nullptr) : dflt;
}

bool pins_load_arm(const char* path, char* err, int errlen) {
  FILE* f = fopen(path, "r");
  if (!f) {
    snprintf(err, errlen, "cannot read arm description %s", path);
    return false;
  }
  static char text[16384];
  size_t n = fread(text, 1, sizeof(text) - 1, f);
  text[n] = 0;
  fclose(f);
  z_min_mm = num_after(text, "\"z_axis\"", "\"min_mm\"", z_min_mm);
  z_max_mm = num_after(text, "\"z_axis\"", "\"max_mm\"", z_max_mm);
  z_us_min = num_after(text, "\"z_axis\"", "\"pulse_at_min_us\"", z_us_min);
  z_us_max = num_after(text, "\"z_axis\"", "\"pulse_at_max_us\"", z_us_max);
  grip_closed_us = num_after(text, "\"gripper\"", "\"closed_us\"", grip_closed_us);
  grip_open_us = num_after(text, "\"gripper\"", "\"open_us\"", grip_open_us);
  return true;
}

static void report_pwm(PwmPin& p) {
  if (!p.active) {
    trace_event("pwm", "\"pin\":\"%s\",\"us\":0,\"active\":false", p.name);
  } else if (p.bit == 5) {
    double z = z_min_mm + (p.width_us - z_us_min) * (z_max_mm - z_min_mm) / (z_us_max - z_us_min);
    trace_event("pwm", "\"pin\":\"z\",\"us\":%.2f,\"period_us\":%.1f,\"active\":true,\"z_mm\":%.2f",
                p.width_us, p.period_us, z);
  } else {
    double pct = (p.width_us - grip_closed_us) * 100.0 / (grip_open_us - grip_closed_us);
    trace_event("pwm",
                "\"pin\":\"gripper\",\"us\":%.2f,\"period_us\":%.1f,\"active\":true,"
                "\"open_pct\":%.1f",
                p.width_us, p.period_us, pct);
  }
  p.reported_us = p.active ? p.width_us : 0;
}

static void pwm_edge(PwmPin& p, uint32_t value) {
  uint64_t now = g_sim.avr->cycle;
  if (value) {
    if (p.rise) p.period_us = (double)(now - p.rise) / (kCpuHz / 1e6);
    p.rise = now;
    p.last_rise = now;
  } else if (p.rise) {
    p.width_us = (double)(now - p.rise) / (kCpuHz / 1e6);
    bool was_active = p.active;
    p.active = true;
    // a change below a quarter of a microsecond is the timer's own jitter, not a new command
    if (!was_active || fabs(p.width_us - p.reported_us) >= 0.25) report_pwm(p);
  }
}

// While Timer1 drives OC1A/OC1B the pulse is taken from its compare output (simavr re-raises
// the pin from PORTB on any PORTB/PINB write, which would fake an edge); otherwise from the pin.
static bool timer_drives(const PwmPin& p) {
  uint8_t tccr1a = g_sim.avr->data[0x80];
  return p.bit == 5 ? (tccr1a & 0xC0) : (tccr1a & 0x30);
}
static void on_pwm_pin(struct avr_irq_t*, uint32_t value, void* param) {
  PwmPin& p = *(PwmPin*)param;
  if (!timer_drives(p)) pwm_edge(p, value);
}
static void on_pwm_comp(struct avr_irq_t*, uint32_t value, void* param) {
  PwmPin& p = *(PwmPin*)param;
  if (timer_drives(p)) pwm_edge(p, value & 1);
}

static void on_led(struct avr_irq_t*, uint32_t value, void* param) {
  Led& l = *(Led*)param;
  int v = value ? 1 : 0;
  if (v == l.value) return;
  l.value = v;
  trace_event("led", "\"led\":\"%s\",\"on\":%s", l.name, v ? "true" : "false");
}

// Bench markers: the firmware writes a region id (1..255) to GPIOR0 at its start and 0 at
// its end; each region's cycles go to the trace (docs/simulator.md, "Bench markers").
static void on_gpior0(struct avr_t* avr, avr_io_addr_t addr, uint8_t v, void*) {
  avr->data[addr] = v;
  uint64_t now = avr->cycle;
  if (v) {
    g_mark_open = v;
    g_marks[v].start = now;
  } else if (g_mark_open) {
    MarkStats& m = g_marks[g_mark_open];
    uint64_t c = now - m.start;
    m.count++;
    m.total += c;
    if (m.count == 1 || c < m.min) m.min = c;
    if (c > m.max) m.max = c;
    trace_event("mark", "\"id\":%u,\"cycles\":%llu", g_mark_open, (unsigned long long)c);
    g_mark_open = 0;
  }
}

void pins_setup(Sim& s) {
  for (auto& l : g_leds)
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_IOPORT_GETIRQ(l.port), l.bit), on_led,
                            &l);
  for (int i = 0; i < 2; i++) {
    PwmPin& p = g_pwm[i];
    avr_irq_register_notify(avr_io_getirq(s.avr, AVR_IOCTL_IOPORT_GETIRQ('B'), p.bit), on_pwm_pin,
                            &p);
    avr_irq_register_notify(
        avr_io_getirq(s.avr, AVR_IOCTL_TIMER_GETIRQ('1'), TIMER_IRQ_OUT_COMP + i), on_pwm_comp, &p);
  }
  avr_register_io_write(s.avr, 0x3E, on_gpior0, nullptr);  // GPIOR0
}

void pins_tick(Sim& s) {
  uint64_t now = s.avr->cycle;
  for (auto& p : g_pwm) {
    // three missed 20 ms frames: the pulse train has stopped (servo limp)
    if (p.active && now - p.last_rise > 3 * 20 * 16000ull) {
      p.active = false;
      p.rise = 0;
      report_pwm(p);
    }
  }
}

void pins_after_reset() {
  // a reset floats every pin: the LEDs go dark at once, the pulse trains stop
  for (auto& l : g_leds) {
    if (l.value == 1) trace_event("led", "\"led\":\"%s\",\"on\":false", l.name);
    l.value = 0;
  }
  for (auto& p : g_pwm) p.rise = 0;
  g_mark_open = 0;
}

void pins_report() {
  for (int i = 1; i < 256; i++) {
    MarkStats& m = g_marks[i];
    if (m.count)
      log_line("marker %d: %llu runs, cycles min %llu mean %.0f max %llu", i,
               (unsigned long long)m.count, (unsigned long long)m.min, (double)m.total / m.count,
               (unsigned long long)m.max);
  }
}

}  // namespace vr
