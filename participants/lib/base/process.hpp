// Child processes: the mission launcher starts every participant as its own process, and
// the multi-process tests do the same. Spawn an executable with extra environment, its
// stdout and stderr to files, signal it, wait with a timeout.
//
// Invariants: a child never outlives its parent (PR_SET_PDEATHSIG: SIGTERM if the parent
// dies, even by SIGKILL); the destructor kills a child still running and reaps it, so no
// zombie and no orphan is left on any exit path. The child starts with an empty signal
// mask, SIGPIPE at its default, and in a process group of its own (so a terminal's Ctrl-C
// reaches only the parent, which stops its children itself).
#pragma once

#include <sys/types.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace vlrr {

class ChildProcess {
 public:
  // argv[0] is a path (absolute or relative to the working directory). stdout and stderr go
  // to out_path and err_path (the same file for both when equal; "" for /dev/null).
  // Throws std::runtime_error if the program does not exist or fork fails.
  ChildProcess(std::vector<std::string> argv, const std::string& out_path, const std::string& err_path,
               const std::map<std::string, std::string>& env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& program() const { return program_; }
  bool running();
  void signal(int sig);
  // Waits up to timeout_s; true if it exited (exit_code() then valid).
  bool wait(double timeout_s);
  // The code, or 128 + signal number if a signal ended it; -1 while running.
  int exit_code() const { return code_; }

 private:
  pid_t pid_ = -1;
  bool done_ = false;
  int code_ = -1;
  std::string program_;
};

// SIGTERM to every running child (in the order given), then waits up to grace_s for all of
// them; SIGKILL and reap whatever is left. Returns the number that had to be killed.
int stop_children(const std::vector<ChildProcess*>& children, double grace_s);

// Polls `pred` every 10 ms until true or timeout_s; returns its last value.
bool eventually(const std::function<bool()>& pred, double timeout_s);

// Directory of the running executable (/proc/self/exe), e.g. build/bin.
std::string executable_dir();

// CPU time (user + system) a process has used so far [s], from /proc/PID/stat; -1 if unreadable.
double process_cpu_seconds(pid_t pid);

// Raises the calling thread's nice value by `by` (at most 19): a background worker (the
// planner, the NMPC's start-up probe) yields the cores to the real-time loops. No-op for
// by <= 0 or off Linux. A thread that runs real-time (it inherited SCHED_FIFO from a
// participant started with --realtime-priority) drops to SCHED_FIFO priority 1 instead: below
// every control loop, still above the machine's ordinary load (a parallel build).
void lower_thread_priority(int by);

// The calling thread (and the threads it starts from now on, which inherit it) scheduled
// SCHED_FIFO at `priority` (1..98). "" on success, else why not (e.g. not root and no
// CAP_SYS_NICE); nothing changes then. Linux only.
std::string set_realtime_priority(int priority);

}  // namespace vlrr
