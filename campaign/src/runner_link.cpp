#include "runner_link.h"

#include <poll.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "ftsim/base/check.h"

namespace ftsim::campaign {
namespace {

void writeAll(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the other side is gone: its EOF tells the reader
    off += static_cast<std::size_t>(n);
  }
}

// Reads until a full line is in `buffer`; false at EOF or error.
bool readLine(int fd, std::string& buffer, std::string& line) {
  for (;;) {
    if (const auto nl = buffer.find('\n'); nl != std::string::npos) {
      line = buffer.substr(0, nl);
      buffer.erase(0, nl + 1);
      return true;
    }
    char chunk[65536];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    buffer.append(chunk, static_cast<std::size_t>(n));
  }
}

class SocketCoordinator : public CoordinatorLink {
 public:
  explicit SocketCoordinator(int fd) : fd_(fd) {}
  void send(const std::string& line) override { writeAll(fd_, line + "\n"); }
  std::string receive() override {
    std::string line;
    return readLine(fd_, buffer_, line) ? line : std::string();
  }

 private:
  int fd_;
  std::string buffer_;
};

}  // namespace

ForkedRunners::ForkedRunners(int n, const std::function<void(CoordinatorLink&)>& body) {
  FTSIM_CHECK(n >= 1, "at least one runner");
  const pid_t parent = ::getpid();
  std::fflush(nullptr);  // nothing buffered is written twice
  try {
    spawn(n, parent, body);
  } catch (...) {
    // The runners started so far go: their links close, they are reaped.
    for (Child& c : children_) {
      ::close(c.fd);
      c.fd = -1;
      ::kill(c.pid, SIGKILL);
    }
    close();
    throw;
  }
}

namespace {

// Runner `i` and the workers it starts (they inherit the mask) share one CPU
// of those this process may use, round robin. A runner and its workers
// take turns — one waits while the other works — so they lose nothing by
// sharing a CPU, and every hand-over between them stays on it: no wake-up
// of another CPU, and the job's bytes are still in its cache. Performance
// only; where the mask cannot be read or set, the kernel places them.
void pinToCpu(int i) {
  cpu_set_t allowed;
  if (::sched_getaffinity(0, sizeof allowed, &allowed) != 0) return;
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &allowed)) cpus.push_back(c);
  if (cpus.size() < 2) return;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpus[static_cast<std::size_t>(i) % cpus.size()], &one);
  ::sched_setaffinity(0, sizeof one, &one);
}

}  // namespace

void ForkedRunners::spawn(int n, pid_t parent, const std::function<void(CoordinatorLink&)>& body) {
  for (int i = 0; i < n; ++i) {
    int sv[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
      throw std::runtime_error(std::string("socketpair: ") + std::strerror(errno));
    const pid_t pid = ::fork();
    if (pid < 0) {
      const int e = errno;
      ::close(sv[0]);
      ::close(sv[1]);
      throw std::runtime_error(std::string("fork: ") + std::strerror(e));
    }
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(1);  // the coordinator died before prctl
      ::close(sv[0]);
      for (const Child& c : children_) ::close(c.fd);
      pinToCpu(i);
      int code = 0;
      {
        SocketCoordinator link(sv[1]);
        try {
          body(link);
        } catch (...) {
          code = 1;
        }
      }
      std::fflush(nullptr);
      ::_exit(code);
    }
    ::close(sv[1]);
    children_.push_back({pid, sv[0], {}, false});
  }
}

ForkedRunners::~ForkedRunners() {
  for (Child& c : children_) {
    if (c.fd >= 0) ::close(c.fd);
    c.fd = -1;
  }
  close();
}

void ForkedRunners::send(int runner, const std::string& line) {
  Child& c = children_.at(static_cast<std::size_t>(runner));
  if (!c.gone) writeAll(c.fd, line + "\n");
}

std::pair<int, std::string> ForkedRunners::receive() {
  for (;;) {
    for (std::size_t i = 0; i < children_.size(); ++i) {
      Child& c = children_[i];
      if (const auto nl = c.buffer.find('\n'); nl != std::string::npos) {
        std::string line = c.buffer.substr(0, nl);
        c.buffer.erase(0, nl + 1);
        return {static_cast<int>(i), line};
      }
    }
    std::vector<pollfd> fds;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < children_.size(); ++i)
      if (!children_[i].gone) {
        fds.push_back({children_[i].fd, POLLIN, 0});
        which.push_back(i);
      }
    FTSIM_CHECK(!fds.empty(), "receive() with a runner left");
    if (::poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("poll: ") + std::strerror(errno));
    }
    for (std::size_t k = 0; k < fds.size(); ++k) {
      if (!(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      Child& c = children_[which[k]];
      char chunk[65536];
      const ssize_t n = ::read(c.fd, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        c.gone = true;
        return {static_cast<int>(which[k]), std::string()};
      }
      c.buffer.append(chunk, static_cast<std::size_t>(n));
    }
  }
}

std::string ForkedRunners::goneWhy(int runner) {
  Child& c = children_.at(static_cast<std::size_t>(runner));
  if (c.pid <= 0) return "it exited";
  int status = 0;
  pid_t got = -1;
  while ((got = ::waitpid(c.pid, &status, 0)) < 0 && errno == EINTR) {
  }
  if (got != c.pid) return "it is gone";
  c.pid = -1;
  if (WIFSIGNALED(status))
    return std::string("it was killed by signal ") + std::to_string(WTERMSIG(status)) + " (" +
           ::strsignal(WTERMSIG(status)) + ")";
  return "it exited with status " + std::to_string(WEXITSTATUS(status));
}

void ForkedRunners::close() {
  for (Child& c : children_) {
    if (c.pid <= 0) continue;
    int status = 0;
    while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
    c.pid = -1;
  }
}

}  // namespace ftsim::campaign
