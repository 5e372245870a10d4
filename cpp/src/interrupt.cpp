// Cooperative interruption of long calls; see dsrsic/detail/interrupt.hpp.
#include "dsrsic/detail/interrupt.hpp"

#include <atomic>
#include <chrono>

namespace dsrsic::detail {

namespace {

std::atomic<InterruptHook> g_hook{nullptr};
std::atomic<bool> g_pending{false};

// Rate limit of the hook, per thread: the time of this thread's last hook call.
thread_local std::chrono::steady_clock::time_point t_last_poll{};

// Calls the hook if this thread has not called it within kPollIntervalMs; raises the flag on a stop.
bool poll_hook() {
  if (g_pending.load(std::memory_order_relaxed)) return true;
  const InterruptHook hook = g_hook.load(std::memory_order_relaxed);
  if (hook == nullptr) return false;
  const auto now = std::chrono::steady_clock::now();
  if (now - t_last_poll < std::chrono::milliseconds(kPollIntervalMs)) return false;
  t_last_poll = now;
  if (!hook()) return false;
  g_pending.store(true, std::memory_order_relaxed);
  return true;
}

}  // namespace

const char* Interrupted::what() const noexcept { return "dsrsic: the call was interrupted"; }

void set_interrupt_hook(InterruptHook hook) { g_hook.store(hook, std::memory_order_relaxed); }

bool interrupt_pending() { return g_pending.load(std::memory_order_relaxed); }

void clear_interrupt() { g_pending.store(false, std::memory_order_relaxed); }

void poll_interrupt() {
  if (poll_hook()) throw Interrupted();
}

bool interrupt_requested_in_region() { return poll_hook(); }

}  // namespace dsrsic::detail
