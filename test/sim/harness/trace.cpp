// The trace: JSON lines (t_s, cyc, kind, ...) to a file or to every client of a unix socket.
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "sim.h"

namespace vr {

static FILE* g_file = nullptr;
static int g_listen_fd = -1;
static int g_clients[16];
static int g_client_count = 0;
static char g_where[300] = "";
static char g_buf[1 << 16];
static size_t g_len = 0;

// Bytes of one port and direction are grouped into one event until the line goes quiet,
// so a 20-byte S_JOG is one trace line, not twenty.
struct UartRun {
  const char* port;
  const char* dir;
  double t_s;
  uint64_t cyc;
  uint64_t last_cyc;
  char hex[2 * 256 + 1];
  int n;
};
static UartRun g_runs[6];

const char* trace_where() { return g_where; }

bool trace_open(const char* spec, char* err, int errlen) {
  if (!spec) return true;
  if (strncmp(spec, "unix:", 5) == 0) {
    const char* path = spec + 5;
    g_listen_fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    struct sockaddr_un a;
    memset(&a, 0, sizeof(a));
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof(a.sun_path), "%s", path);
    unlink(path);
    if (bind(g_listen_fd, (struct sockaddr*)&a, sizeof(a)) != 0 || listen(g_listen_fd, 8) != 0) {
      snprintf(err, errlen, "cannot listen on trace socket %s: %s", path, strerror(errno));
      return false;
    }
  } else {
    g_file = fopen(spec, "w");
    if (!g_file) {
      snprintf(err, errlen, "cannot write trace file %s: %s", spec, strerror(errno));
      return false;
    }
  }
  snprintf(g_where, sizeof(g_where), "%s", spec);
  return true;
}

static bool enabled() { return g_file || g_listen_fd >= 0; }

static void append(const char* text, size_t n) {
  if (g_len + n > sizeof(g_buf)) trace_flush();
  if (n > sizeof(g_buf)) return;
  memcpy(g_buf + g_len, text, n);
  g_len += n;
}

static void emit_run(UartRun& r) {
  if (r.n == 0) return;
  char line[700];
  int n = snprintf(line, sizeof(line),
                   "{\"t_s\":%.7f,\"cyc\":%llu,\"kind\":\"uart\",\"port\":\"%s\",\"dir\":\"%s\","
                   "\"hex\":\"%s\"}\n",
                   r.t_s, (unsigned long long)r.cyc, r.port, r.dir, r.hex);
  append(line, (size_t)n);
  r.n = 0;
}

void trace_uart(const char* port, const char* dir, uint8_t byte) {
  if (!enabled()) return;
  int slot = (port[0] == 'u' ? 0 : port[0] == 'w' ? 2 : 4) + (dir[0] == 't' ? 1 : 0);
  UartRun& r = g_runs[slot];
  uint64_t now = g_sim.avr->cycle;
  // a gap of more than ~2 frames at 115200 (3000 cycles) starts a new event
  if (r.n > 0 && (now - r.last_cyc > 3000 || r.n >= 256)) emit_run(r);
  if (r.n == 0) {
    r.port = port;
    r.dir = dir;
    r.cyc = now;
    r.t_s = g_sim.t_s();
  }
  static const char kHex[] = "0123456789abcdef";
  r.hex[2 * r.n] = kHex[byte >> 4];
  r.hex[2 * r.n + 1] = kHex[byte & 15];
  r.hex[2 * r.n + 2] = 0;
  r.n++;
  r.last_cyc = now;
}

void trace_event(const char* kind, const char* fields_fmt, ...) {
  if (!enabled()) return;
  // pending byte runs go first so the trace stays in time order
  for (auto& r : g_runs) emit_run(r);
  char line[2048];
  int n = snprintf(line, sizeof(line), "{\"t_s\":%.7f,\"cyc\":%llu,\"kind\":\"%s\"", g_sim.t_s(),
                   (unsigned long long)g_sim.avr->cycle, kind);
  if (fields_fmt && fields_fmt[0]) {
    line[n++] = ',';
    va_list ap;
    va_start(ap, fields_fmt);
    n += vsnprintf(line + n, sizeof(line) - n - 3, fields_fmt, ap);
    va_end(ap);
  }
  if (n > (int)sizeof(line) - 3) n = sizeof(line) - 3;
  line[n++] = '}';
  line[n++] = '\n';
  append(line, (size_t)n);
}

void trace_poll() {
  if (g_listen_fd < 0) return;
  int fd;
  while ((fd = accept4(g_listen_fd, nullptr, nullptr, SOCK_CLOEXEC)) >= 0) {
    if (g_client_count < 16) g_clients[g_client_count++] = fd;
    else close(fd);
  }
}

void trace_flush() {
  uint64_t now = g_sim.avr ? g_sim.avr->cycle : 0;
  for (auto& r : g_runs)
    if (r.n > 0 && now - r.last_cyc > 3000) emit_run(r);
  if (g_len == 0) return;
  if (g_file) {
    fwrite(g_buf, 1, g_len, g_file);
    fflush(g_file);
  }
  for (int i = 0; i < g_client_count;) {
    // a blocking write keeps the trace whole; a reader that has gone away is dropped
    ssize_t n = send(g_clients[i], g_buf, g_len, MSG_NOSIGNAL);
    if (n < 0) {
      close(g_clients[i]);
      g_clients[i] = g_clients[--g_client_count];
    } else {
      i++;
    }
  }
  g_len = 0;
}

void trace_close() {
  for (auto& r : g_runs) emit_run(r);
  trace_flush();
  if (g_file) fclose(g_file);
  g_file = nullptr;
}

}  // namespace vr
