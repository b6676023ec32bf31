// Time since this process started, for start-up figures: the kernel's start time of the process
// (/proc/self/stat, in clock ticks since boot, 10 ms apart on Debian's kernels) against
// CLOCK_BOOTTIME. Also the wall clock, for a launcher that timed the start itself.
#pragma once

namespace rt {

// Seconds from the process's start to now; negative when /proc is unreadable. Its resolution is
// the kernel's clock tick: a launcher's own timestamp (see unixSeconds) is finer.
double secondsSinceProcessStart();

// Seconds since the Unix epoch (CLOCK_REALTIME).
double unixSeconds();

}  // namespace rt
