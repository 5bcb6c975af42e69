// Commands to the harness: timed ones from --inject and --script, live ones on a unix socket.
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "sim.h"

namespace vr {

struct Scheduled {
  double t_s;
  char cmd[160];
};
static Scheduled g_sched[256];
static int g_sched_count = 0;

static int g_listen = -1;
struct Client {
  int fd;
  char line[512];
  int len;
};
static Client g_clients[8];
static int g_client_count = 0;

bool control_schedule(Sim& s, const char* line, char* err, int errlen) {
  char* end;
  double t = strtod(line, &end);
  while (*end == ' ' || *end == '\t') end++;
  if (end == line || !*end || !(t >= 0)) {
    snprintf(err, errlen, "want 'T_S command' (e.g. '1.5 servo 2 overload'), got '%s'", line);
    return false;
  }
  if (g_sched_count >= 256) {
    snprintf(err, errlen, "too many scheduled commands (256 at most)");
    return false;
  }
  int i = g_sched_count++;
  while (i > 0 && g_sched[i - 1].t_s > t) {  // keep the list in time order
    g_sched[i] = g_sched[i - 1];
    i--;
  }
  g_sched[i].t_s = t;
  snprintf(g_sched[i].cmd, sizeof(g_sched[i].cmd), "%s", end);
  size_t n = strlen(g_sched[i].cmd);
  while (n && (g_sched[i].cmd[n - 1] == '\n' || g_sched[i].cmd[n - 1] == '\r'))
    g_sched[i].cmd[--n] = 0;
  return true;
}

bool control_setup(Sim& s, char* err, int errlen) {
  if (s.opt.script) {
    FILE* f = fopen(s.opt.script, "r");
    if (!f) {
      snprintf(err, errlen, "cannot read fault script %s: %s", s.opt.script, strerror(errno));
      return false;
    }
    char line[256];
    int no = 0;
    while (fgets(line, sizeof(line), f)) {
      no++;
      char* p = line;
      while (*p == ' ' || *p == '\t') p++;
      if (*p == '#' || *p == '\n' || *p == 0) continue;
      char e[200];
      if (!control_schedule(s, p, e, sizeof(e))) {
        snprintf(err, errlen, "%s:%d: %s", s.opt.script, no, e);
        fclose(f);
        return false;
      }
    }
    fclose(f);
  }
  if (s.opt.control) {
    g_listen = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    struct sockaddr_un a;
    memset(&a, 0, sizeof(a));
    a.sun_family = AF_UNIX;
    snprintf(a.sun_path, sizeof(a.sun_path), "%s", s.opt.control);
    unlink(s.opt.control);
    if (bind(g_listen, (struct sockaddr*)&a, sizeof(a)) != 0 || listen(g_listen, 4) != 0) {
      snprintf(err, errlen, "cannot listen on control socket %s: %s", s.opt.control,
               strerror(errno));
      return false;
    }
  }
  return true;
}

void control_tick(Sim& s) {
  while (g_sched_count > 0 && g_sched[0].t_s <= s.t_s()) {
    Scheduled c = g_sched[0];
    memmove(g_sched, g_sched + 1, (--g_sched_count) * sizeof(Scheduled));
    char reply[1000];
    if (!run_command(s, c.cmd, reply, sizeof(reply)))
      log_line("scheduled command '%s' failed: %s", c.cmd, reply);
  }
}

static void json_escape(const char* in, char* out, int len) {
  int k = 0;
  for (; *in && k < len - 3; in++) {
    if (*in == '"' || *in == '\\') out[k++] = '\\';
    out[k++] = (*in >= 32) ? *in : ' ';
  }
  out[k] = 0;
}

void control_host_io(Sim& s) {
  if (g_listen < 0) return;
  int fd;
  while ((fd = accept4(g_listen, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC)) >= 0) {
    if (g_client_count < 8) g_clients[g_client_count++] = {fd, {0}, 0};
    else close(fd);
  }
  for (int i = 0; i < g_client_count;) {
    Client& c = g_clients[i];
    char buf[256];
    ssize_t n = read(c.fd, buf, sizeof(buf));
    if (n == 0 || (n < 0 && errno != EAGAIN)) {
      close(c.fd);
      g_clients[i] = g_clients[--g_client_count];
      continue;
    }
    for (ssize_t k = 0; k < n; k++) {
      if (buf[k] == '\n') {
        c.line[c.len] = 0;
        if (c.len && c.line[c.len - 1] == '\r') c.line[c.len - 1] = 0;
        char reply[1000], esc[1000], out[1100];
        bool ok = run_command(s, c.line, reply, sizeof(reply));
        if (reply[0] == '{') snprintf(out, sizeof(out), "%s\n", reply);
        else {
          json_escape(reply, esc, sizeof(esc));
          snprintf(out, sizeof(out), "{\"ok\":%s,\"t_s\":%.7f,\"msg\":\"%s\"}\n",
                   ok ? "true" : "false", s.t_s(), esc);
        }
        if (write(c.fd, out, strlen(out)) < 0) { /* the client left; dropped on next read */ }
        c.len = 0;
      } else if (c.len < (int)sizeof(c.line) - 1) {
        c.line[c.len++] = buf[k];
      }
    }
    i++;
  }
}

bool run_command(Sim& s, const char* cmd, char* reply, int replylen) {
  while (*cmd == ' ') cmd++;
  if (!strncmp(cmd, "servo ", 6) || !strncmp(cmd, "fault ", 6))
    return bus_command(s, cmd, reply, replylen);
  if (!strncmp(cmd, "at ", 3)) {
    if (!control_schedule(s, cmd + 3, reply, replylen)) return false;
    snprintf(reply, replylen, "scheduled");
    return true;
  }
  if (!strcmp(cmd, "reset")) {
    request_reset("control");
    snprintf(reply, replylen, "reset");
    return true;
  }
  if (!strcmp(cmd, "stats")) {
    stats_json(reply, replylen);
    return true;
  }
  if (!strcmp(cmd, "quit")) {
    request_quit();
    snprintf(reply, replylen, "quitting");
    return true;
  }
  snprintf(reply, replylen,
           "unknown command '%s' (servo ID ..., at T_S CMD, reset, stats, quit)", cmd);
  return false;
}

}  // namespace vr
