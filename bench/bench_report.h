// What the bench programs share in writing reports: figures, JSON strings, load average, output
// files. Also their wall clock (Clock, secondsSince) and this process's memory (statusBytes,
// resetPeak).
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace bench {

using Clock = std::chrono::steady_clock;

inline double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A field of /proc/self/status ("VmRSS", "VmHWM") in bytes (the file gives kB), or -1.
inline long long statusBytes(const char* field) {
  std::ifstream f("/proc/self/status");
  std::string line;
  const size_t n = std::strlen(field);
  while (std::getline(f, line))
    if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':')
      return std::atoll(line.c_str() + n + 1) * 1024;
  return -1;
}

// Resets VmHWM to the current VmRSS (Linux ≥ 4.0); false where the kernel refuses.
inline bool resetPeak() {
  std::ofstream f("/proc/self/clear_refs");
  f << "5";
  f.close();
  return bool(f);
}

// One number through a printf format ("%.2f"), as text.
inline std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// `s` as a JSON string literal: quotes and backslashes escaped, control characters as \u00XX.
inline std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// The first three fields of /proc/loadavg (other processes share the machine), or `unknown`.
inline std::string loadAverage(const std::string& unknown = "?") {
  std::ifstream f("/proc/loadavg");
  std::string a, b, c;
  if (!(f >> a >> b >> c)) return unknown;
  return a + " " + b + " " + c;
}

// Creates the directory an output file goes in, when the path names one.
inline void makeParentDirectory(const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
}

// `path` opened for writing, its directory created first; throws "cannot write PATH" when it cannot
// be.
inline std::ofstream openOutput(const std::string& path) {
  makeParentDirectory(path);
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}

// A file beside `path` named by its stem and `suffix`: (out/x.csv, ".md") → out/x.md.
inline std::string besidePath(const std::string& path, const std::string& suffix) {
  const std::filesystem::path p(path);
  return (p.parent_path() / p.stem()).string() + suffix;
}

}  // namespace bench
