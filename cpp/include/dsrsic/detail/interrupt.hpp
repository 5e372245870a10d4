// Cooperative interruption of long calls (issue 12: Ctrl-C must stop any call within about a second).
//
// The library does not depend on Python. A host (the Python bindings) installs one hook, a plain function
// that returns true when the running call must stop (the bindings: a SIGINT is pending on the main thread,
// PyErr_CheckSignals() with the GIL re-acquired). Long computations poll at their outer loop boundaries (per
// target, per Levenberg-Marquardt iteration, per CPI of a batch, per slab of the direct 4-D search, per
// target of the simulator, per FIM row of the CRB); a poll calls the hook at most once per kPollInterval on
// each thread, so its cost is one steady_clock read (~20 ns) at sites that are at least microseconds apart.
//
// When the hook asks to stop, a process-wide atomic flag is raised, and every poll of every thread then
// stops: outside an OpenMP parallel region poll_interrupt() throws dsrsic::detail::Interrupted; inside one,
// a RegionInterrupt only records the stop (an exception must not leave a parallel region), the threads
// skip their remaining work, and the encountering thread calls RegionInterrupt::rethrow() after the
// region. The caller (the bindings' exception translator) clears the flag with clear_interrupt() once
// the exception has reached it, so the next call runs normally. A stopped call leaves no state behind: every
// object of the library is immutable during a call (Estimator::estimate is const).
#pragma once

#include <atomic>
#include <exception>

namespace dsrsic::detail {

/// Thrown by a poll after the hook asked to stop. Not derived from std::invalid_argument: it is no input error.
class Interrupted : public std::exception {
 public:
  const char* what() const noexcept override;
};

/// The hook: returns true to stop the running call. It may be called from any thread that runs library
/// code (including OpenMP worker threads), at most once per kPollInterval per thread, and must be cheap
/// when it has nothing to do (the bindings return false at once off the main thread).
using InterruptHook = bool (*)();

/// Minimum time between two hook calls of one thread [ms] (a stop is seen within about this time).
inline constexpr int kPollIntervalMs = 20;

/// Installs `hook` (nullptr: none, the default; polls then cost one atomic load).
void set_interrupt_hook(InterruptHook hook);

/// True once a hook has asked to stop and until clear_interrupt(); one relaxed atomic load, any thread.
bool interrupt_pending();

/// Lowers the flag (called once the Interrupted exception has reached the host).
void clear_interrupt();

/// Outside a parallel region: throws Interrupted if the flag is up or the (rate-limited) hook asks to stop.
void poll_interrupt();

/// Inside a parallel region (any thread): true if the flag is up or the (rate-limited) hook asks to stop;
/// never throws. The encountering thread calls throw_if_interrupted() after the region.
bool interrupt_requested_in_region();

/// Stop state of one parallel region: poll() from any thread inside it, rethrow() after it. The stop is
/// recorded locally, so that the region's result is refused even if another call lowers the global flag.
class RegionInterrupt {
 public:
  /// True once any thread of the region has seen a stop (then skip the remaining work).
  bool poll() {
    if (stop_.load(std::memory_order_relaxed)) return true;
    if (!interrupt_requested_in_region()) return false;
    stop_.store(true, std::memory_order_relaxed);
    return true;
  }
  /// Throws Interrupted if poll() ever returned true (call after the region, outside it).
  void rethrow() const {
    if (stop_.load(std::memory_order_relaxed)) throw Interrupted();
  }

 private:
  std::atomic<bool> stop_{false};
};

}  // namespace dsrsic::detail
