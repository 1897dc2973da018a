// CPU time of the whole process (every thread: ours, OpenEXR's), for benchmarks on shared
// machines where wall time mostly measures the other users.
#pragma once

#include <sys/resource.h>

#include <ctime>

namespace facerelight::bench {

/// User + system CPU time of this process so far, in ms.
inline double process_cpu_ms()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// The same from the process CPU-time clock (ns resolution, for short kernels).
inline double process_cpu_clock_ms()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

}  // namespace facerelight::bench
