// Clean shutdown on SIGINT/SIGTERM, whatever threads a library started.
//
// Construct one in main(). It installs a process-wide sigaction handler for SIGINT and
// SIGTERM that only records the signal and writes one byte to a self-pipe; its own thread
// reads the pipe and wakes wait_for(). So it does not matter which thread the kernel picks
// for the signal: a thread a library started before main() (OpenBLAS's pthreads build
// starts its workers when it loads) runs the same handler, and nothing but the handler's
// two async-signal-safe calls runs in signal context.
//
// Decided here for every participant and the CLI:
// - SIGPIPE is ignored: a write to a closed socket or pipe fails with EPIPE instead of
//   killing the process (a program that writes to stdout checks the stream and stops).
// - A second SIGINT/SIGTERM after the first asked for a clean stop ends the process at
//   once (_exit with 128 + signal): the user's "really stop now" when a clean stop hangs
//   (exit_at_signal(3) moves that to the third, for a program that uses the second).
//   The launcher starts its children in their own process group, so one Ctrl-C on a
//   terminal reaches the launcher only, and the children get exactly one SIGTERM from it.
// Only one Shutdown may exist at a time (the handler and the pipe are process-wide).
#pragma once

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace vlrr {

class Shutdown {
 public:
  Shutdown();
  ~Shutdown();
  Shutdown(const Shutdown&) = delete;
  Shutdown& operator=(const Shutdown&) = delete;

  bool requested() const { return requested_.load(); }
  // The signal that asked for shutdown (0 if stop() was called or none yet).
  int signal() const { return signal_.load(); }
  // Asks for shutdown from inside the process.
  void stop();
  // SIGINT/SIGTERM received since this Shutdown was made.
  int signals() const;
  // The n-th signal ends the process at once (default 2). A program that uses the second
  // signal itself (vlrr mission run: the first lands, the second kills) sets 3.
  void exit_at_signal(int n);
  // Blocks until shutdown is requested or timeout_s passes; true if requested.
  bool wait_for(double timeout_s);
  void wait();

 private:
  std::atomic<bool> requested_{false};
  std::atomic<int> signal_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread waiter_;
};

}  // namespace vlrr
