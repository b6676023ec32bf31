#include "process_clock.h"

#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace rt {

namespace {

// Field 22 of /proc/self/stat: the start time in clock ticks after boot. The command name (field
// 2) is in parentheses and may hold spaces, so fields are counted from the last ')'.
double processStartSeconds() {
  std::ifstream in("/proc/self/stat");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t close = text.rfind(')');
  if (close == std::string::npos) return -1.0;
  const char* p = text.c_str() + close + 1;
  // After ')' come field 3 (state) onwards; the start time is the 20th of those.
  for (int field = 3; field < 22; ++field) {
    while (*p == ' ') ++p;
    while (*p && *p != ' ') ++p;
  }
  unsigned long long ticks = 0;
  if (std::sscanf(p, " %llu", &ticks) != 1) return -1.0;
  const long perSecond = sysconf(_SC_CLK_TCK);
  return perSecond > 0 ? double(ticks) / double(perSecond) : -1.0;
}

double clockSeconds(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

double secondsSinceProcessStart() {
  static const double start = processStartSeconds();
  if (start < 0.0) return -1.0;
  return clockSeconds(CLOCK_BOOTTIME) - start;
}

double unixSeconds() { return clockSeconds(CLOCK_REALTIME); }

}  // namespace rt
