#pragma once
// CPU time and peak memory of this process, reported the way the paper reports CPU rate.
#include <sys/resource.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>

namespace arbor::cli {

/// CPU seconds (user + system) used by this process so far.
inline double process_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// Peak resident memory of this process since the start or the last reset_peak_memory(), MiB:
/// Linux's VmHWM, or getrusage's (whole-process) maximum where /proc is not readable.
inline double peak_memory_mib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;  // in kB
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

/// Restarts the peak (Linux: writing 5 to /proc/self/clear_refs resets VmHWM), so that `arbor
/// compare` reports each mode's own; a no-op where that is not possible.
inline void reset_peak_memory() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
}

/// Hands the heap's free pages back to the system (glibc keeps what a thread freed in its arena), so
/// that the resident memory is what is in use; a no-op elsewhere.
inline void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

/// Measures CPU rate over an interval: 100 % = one core busy the whole time (as `top` shows it).
class CpuMeter {
 public:
  CpuMeter() : cpu0_(process_cpu_s()), wall0_(std::chrono::steady_clock::now()) {}
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  }
  double cpu_s() const { return process_cpu_s() - cpu0_; }
  double cpu_percent() const { return wall_s() > 0 ? 100.0 * cpu_s() / wall_s() : 0.0; }

 private:
  double cpu0_;
  std::chrono::steady_clock::time_point wall0_;
};

}  // namespace arbor::cli
