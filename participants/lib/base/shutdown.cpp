#include "participants/lib/base/shutdown.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <stdexcept>

namespace vlrr {

namespace {

// Process-wide: the handler may run on any thread, before or after a Shutdown exists.
int g_pipe[2] = {-1, -1};
std::atomic<int> g_signals{0};      // signals seen since the current Shutdown was made
std::atomic<bool> g_active{false};  // a Shutdown exists
std::atomic<int> g_exit_at{2};      // the signal (counted from 1) that ends the process at once
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "the signal handler needs lock-free atomics");

constexpr char kWake = 0;  // the destructor's byte: the waiter ends

void write_all(int fd, const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  while (n > 0) {
    const ssize_t w = write(fd, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void on_shutdown_signal(int sig) {
  const int saved_errno = errno;
  const int n = g_signals.fetch_add(1) + 1;
  if (n >= g_exit_at.load()) {
    write_all(2, n == 2 ? "vlrr: second signal during shutdown, exiting now\n"
                        : "vlrr: third signal during shutdown, exiting now\n");
    _exit(128 + sig);
  }
  const char byte = static_cast<char>(sig);
  if (g_pipe[1] >= 0) (void)!write(g_pipe[1], &byte, 1);
  errno = saved_errno;
}

void install_once() {
  static const bool done = [] {
    // Both ends non-blocking: the handler never blocks (a full pipe drops the byte; one
    // is enough), and a new Shutdown can drain what an earlier one left.
    if (pipe2(g_pipe, O_CLOEXEC | O_NONBLOCK) != 0) throw std::runtime_error("Shutdown: pipe2 failed");
    struct sigaction sa {};
    sa.sa_handler = on_shutdown_signal;
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sa.sa_flags = SA_RESTART;  // other threads' system calls go on, not EINTR
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    struct sigaction ign {};
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGPIPE, &ign, nullptr);
    return true;
  }();
  (void)done;
}

}  // namespace

Shutdown::Shutdown() {
  if (g_active.exchange(true)) throw std::logic_error("Shutdown: only one may exist at a time");
  install_once();
  // A signal left from an earlier Shutdown's life is not this one's.
  for (char c; read(g_pipe[0], &c, 1) > 0;) {
  }
  g_signals.store(0);
  g_exit_at.store(2);
  // Unblock the two signals in this thread (a parent may have handed down a blocked mask).
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  waiter_ = std::thread([this] {
    for (;;) {
      pollfd pfd{g_pipe[0], POLLIN, 0};
      if (poll(&pfd, 1, -1) < 0 && errno != EINTR) return;
      char byte = kWake;
      const ssize_t n = read(g_pipe[0], &byte, 1);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0 || byte == kWake) return;
      signal_.store(static_cast<unsigned char>(byte));
      stop();
    }
  });
}

Shutdown::~Shutdown() {
  stop();
  const char byte = kWake;
  (void)!write(g_pipe[1], &byte, 1);
  if (waiter_.joinable()) waiter_.join();
  g_active.store(false);
}

void Shutdown::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    requested_.store(true);
  }
  cv_.notify_all();
}

int Shutdown::signals() const { return g_signals.load(); }

void Shutdown::exit_at_signal(int n) { g_exit_at.store(n < 1 ? 1 : n); }

bool Shutdown::wait_for(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  return cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return requested_.load(); });
}

void Shutdown::wait() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return requested_.load(); });
}

}  // namespace vlrr
