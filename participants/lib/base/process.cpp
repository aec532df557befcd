#include "participants/lib/base/process.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace vlrr {

bool eventually(const std::function<bool()>& pred, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::string executable_dir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? "." : p.substr(0, slash);
}

ChildProcess::ChildProcess(std::vector<std::string> argv, const std::string& out_path, const std::string& err_path,
                           const std::map<std::string, std::string>& env) {
  if (argv.empty()) throw std::invalid_argument("ChildProcess: empty argv");
  program_ = argv[0];
  if (access(program_.c_str(), X_OK) != 0) throw std::runtime_error("cannot run " + program_ + ": not an executable file");
  std::vector<std::string> envs;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    if (!env.count(kv.substr(0, kv.find('=')))) envs.push_back(kv);
  }
  for (const auto& [k, v] : env) envs.push_back(k + "=" + v);
  std::vector<char*> a, ev;  // built before fork: no allocation in the child
  for (auto& s : argv) a.push_back(s.data());
  a.push_back(nullptr);
  for (auto& s : envs) ev.push_back(s.data());
  ev.push_back(nullptr);
  const std::string out = out_path.empty() ? "/dev/null" : out_path;
  const std::string err = err_path.empty() ? "/dev/null" : err_path;
  const bool same = out == err;
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed for " + program_);
  if (pid_ == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(126);  // the parent is already gone
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    // The parent ignores SIGPIPE (Shutdown); an ignored disposition survives exec, so the
    // child gets the default back. Its own process group: a terminal's Ctrl-C reaches the
    // parent alone, which then stops the child with exactly one SIGTERM.
    ::signal(SIGPIPE, SIG_DFL);
    setpgid(0, 0);
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = same ? o : open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (o >= 0) dup2(o, 1);
    if (e >= 0) dup2(e, 2);
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, 0);
    execve(a[0], a.data(), ev.data());
    _exit(127);
  }
}

ChildProcess::~ChildProcess() {
  if (running()) {
    signal(SIGKILL);
    wait(5.0);
  }
}

bool ChildProcess::running() {
  if (done_ || pid_ <= 0) return false;
  int st = 0;
  const pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) {
    done_ = true;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return false;
  }
  return r == 0;
}

void ChildProcess::signal(int sig) {
  if (!done_ && pid_ > 0) kill(pid_, sig);
}

bool ChildProcess::wait(double timeout_s) {
  return eventually([this] { return !running(); }, timeout_s);
}

int stop_children(const std::vector<ChildProcess*>& children, double grace_s) {
  for (auto* c : children)
    if (c && c->running()) c->signal(SIGTERM);
  eventually(
      [&] {
        for (auto* c : children)
          if (c && c->running()) return false;
        return true;
      },
      grace_s);
  int killed = 0;
  for (auto* c : children) {
    if (c && c->running()) {
      c->signal(SIGKILL);
      c->wait(5.0);
      ++killed;
    }
  }
  return killed;
}

void lower_thread_priority(int by) {
#ifdef __linux__
  const int policy = sched_getscheduler(0);
  if (policy == SCHED_FIFO || policy == SCHED_RR) {
    sched_param sp{};
    sp.sched_priority = 1;
    (void)sched_setscheduler(0, SCHED_FIFO, &sp);
    return;
  }
  if (by <= 0) return;
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  errno = 0;
  const int now = ::getpriority(PRIO_PROCESS, tid);
  if (errno == 0) (void)::setpriority(PRIO_PROCESS, tid, std::min(19, now + by));
#else
  (void)by;
#endif
}

std::string set_realtime_priority(int priority) {
#ifdef __linux__
  if (priority < 1 || priority > 98) return "priority " + std::to_string(priority) + " is outside 1..98";
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) return std::strerror(errno);
  return "";
#else
  (void)priority;
  return "real-time scheduling is Linux only";
#endif
}

double process_cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');  // the command name may hold spaces and parentheses
  if (close == std::string::npos) return -1;
  std::istringstream fields(stat.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; fields >> f; ++i) {  // field 3 is the state
    if (i == 14) utime = std::stod(f);
    if (i == 15) {
      stime = std::stod(f);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace vlrr
