#include "tests/support/process.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vlrr::testing {

#ifndef VLRR_TEST_SOURCE_DIR
#define VLRR_TEST_SOURCE_DIR "."
#endif
#ifndef VLRR_TEST_BIN_DIR
#define VLRR_TEST_BIN_DIR "build/bin"
#endif

std::string bin(const std::string& name) {
  const char* d = std::getenv("VLRR_BIN_DIR");
  return std::string(d && *d ? d : VLRR_TEST_BIN_DIR) + "/" + name;
}

std::string source_dir() {
  const char* d = std::getenv("VLRR_SOURCE_DIR");
  return d && *d ? d : VLRR_TEST_SOURCE_DIR;
}

int test_domain() { return 1 + static_cast<int>(getpid() % 200); }

std::string local_qos() { return source_dir() + "/qos/local.xml"; }

Process::Process(std::vector<std::string> argv, std::map<std::string, std::string> env) {
  if (argv.empty()) throw std::invalid_argument("Process: empty argv");
  if (argv[0].find('/') == std::string::npos) argv[0] = bin(argv[0]);
  static int serial = 0;
  const std::string base = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_" + std::to_string(serial++);
  out_path_ = base + ".out";
  err_path_ = base + ".err";
  child_ = std::make_unique<ChildProcess>(std::move(argv), out_path_, err_path_, env);
}

Process::~Process() {
  child_.reset();  // kills and reaps a child still running
  unlink(out_path_.c_str());
  unlink(err_path_.c_str());
}

bool Process::running() { return child_->running(); }
void Process::signal(int sig) { child_->signal(sig); }
bool Process::wait(double timeout_s) { return child_->wait(timeout_s); }

static std::string slurp(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Process::out() const { return slurp(out_path_); }
std::string Process::err() const { return slurp(err_path_); }

}  // namespace vlrr::testing
