// Child processes for multi-process tests: spawn a program of build/bin with extra
// environment, capture its stdout and stderr to files, signal it, wait with a timeout.
// The destructor kills what is still running, so a failing test leaves no orphan.
#pragma once

#include <sys/types.h>

#include <memory>

#include "participants/lib/base/process.hpp"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace vlrr::testing {

class Process {
 public:
  // argv[0] is a program name in build/bin ($VLRR_BIN_DIR overrides) or a path.
  Process(std::vector<std::string> argv, std::map<std::string, std::string> env = {});
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return child_->pid(); }
  bool running();
  void signal(int sig);
  // Waits up to timeout_s; true if it exited (exit_code() then valid).
  bool wait(double timeout_s);
  // Exit status: the code, or 128 + signal number if a signal ended it.
  int exit_code() const { return child_->exit_code(); }
  std::string out() const;  // everything written to stdout so far
  std::string err() const;

 private:
  std::unique_ptr<ChildProcess> child_;
  std::string out_path_, err_path_;
};

// The program's path in build/bin.
std::string bin(const std::string& name);
// The source tree (for qos/, scenes/).
std::string source_dir();
// A DDS domain id of this test process's own, so parallel tests do not see each other.
int test_domain();
// qos/local.xml of the source tree: the profile every multi-process test runs with.
std::string local_qos();
using vlrr::eventually;

}  // namespace vlrr::testing
