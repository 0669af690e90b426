#include "measured_child.h"

#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <fstream>
#include <sstream>

namespace rdmesh::bench {

namespace {

double status_field_bytes(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(field);
  while (std::getline(in, line)) {
    if (line.compare(0, n, field) == 0) {
      std::istringstream s(line.substr(n));
      double kib = 0.0;
      s >> kib;
      return kib * 1024.0;
    }
  }
  return 0.0;
}

bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(w);
  }
  return true;
}

}  // namespace

double peak_rss_bytes() { return status_field_bytes("VmHWM:"); }
double current_rss_bytes() { return status_field_bytes("VmRSS:"); }

double process_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

ChildOutcome run_in_child(const std::function<void(nlohmann::json&)>& work,
                          const ChildLimits& limits) {
  const unsigned timeout_s = limits.timeout_s;
  ChildOutcome out;
  int fds[2];
  if (::pipe(fds) != 0) {
    out.failure = std::string("pipe: ") + std::strerror(errno);
    return out;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    out.failure = std::string("fork: ") + std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    return out;
  }
  if (pid == 0) {
    ::close(fds[0]);
    ::alarm(timeout_s);
    if (limits.memory_bytes > 0.0) {
      struct rlimit rl {};
      rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(limits.memory_bytes);
      ::setrlimit(RLIMIT_DATA, &rl);
    }
    int code = 0;
    nlohmann::json j = nlohmann::json::object();
    try {
      work(j);
    } catch (const std::exception& e) {
      j = {{"error", e.what()}};
      code = 3;
    } catch (...) {
      j = {{"error", "unknown exception"}};
      code = 3;
    }
    const bool written = write_all(fds[1], j.dump());
    ::close(fds[1]);
    std::fflush(stdout);
    ::_exit(written ? code : 4);
  }
  ::close(fds[1]);
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t r = ::read(fds[0], buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    text.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fds[0]);
  int status = 0;
  struct rusage usage {};
  while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  out.child_maxrss_bytes = static_cast<double>(usage.ru_maxrss) * 1024.0;  // KiB on Linux
  out.child_cpu_s = usage.ru_utime.tv_sec + 1e-6 * usage.ru_utime.tv_usec +
                    usage.ru_stime.tv_sec + 1e-6 * usage.ru_stime.tv_usec;
  if (WIFSIGNALED(status)) {
    out.timed_out = WTERMSIG(status) == SIGALRM;
    out.failure = WTERMSIG(status) == SIGALRM
                      ? "timed out after " + std::to_string(timeout_s) + " s"
                      : std::string("killed by signal ") + strsignal(WTERMSIG(status));
    return out;
  }
  try {
    out.result = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    out.failure = std::string("unreadable child report: ") + e.what();
    return out;
  }
  if (WEXITSTATUS(status) != 0) {
    out.failure = out.result.value("error", "exit code " + std::to_string(WEXITSTATUS(status)));
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace rdmesh::bench
