#include "harness/child_process.h"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <sstream>

namespace pcl_spinrec::bench {
namespace {

/// In the forked child: stdout to the pipe's write end `fd_write`, then `args`.
[[noreturn]] void execChild(const std::vector<std::string>& args, int fd_read, int fd_write) {
  dup2(fd_write, STDOUT_FILENO);
  close(fd_read);
  close(fd_write);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

/// Reads `fd` into `text` until the child closes it; kills the child `pid` and returns true
/// when `timeout_s` seconds from `t0` pass first.
bool readUntilTimeout(int fd, pid_t pid, Clock::time_point t0, double timeout_s,
                      std::string& text) {
  char buf[65536];
  for (;;) {
    const double left = timeout_s - since(t0);
    if (left <= 0) {
      kill(pid, SIGKILL);
      return true;
    }
    pollfd p{fd, POLLIN, 0};
    const int n = poll(&p, 1, static_cast<int>(std::min(left, 1.0) * 1000) + 1);
    if (n > 0) {
      const ssize_t got = read(fd, buf, sizeof buf);
      if (got <= 0) return false;
      text.append(buf, static_cast<std::size_t>(got));
    }
  }
}

/// The last complete JSON line of `text` (a killed child may leave a partial one after it).
json lastJsonLine(const std::string& text) {
  json out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '{') continue;
    try {
      out = json::parse(line);
    } catch (const std::exception&) {
    }
  }
  return out;
}

}  // namespace

ChildResult runChild(const std::vector<std::string>& args, double timeout_s) {
  ChildResult res;
  int fd[2];
  if (pipe(fd) != 0) {
    res.status = -1;
    return res;
  }
  const auto t0 = Clock::now();
  const pid_t pid = fork();
  if (pid == 0) execChild(args, fd[0], fd[1]);
  close(fd[1]);
  std::string text;
  res.timed_out = readUntilTimeout(fd[0], pid, t0, timeout_s, text);
  close(fd[0]);
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  res.seconds = since(t0);
  res.peak_mib = static_cast<double>(ru.ru_maxrss) / 1024.0;  // kB on Linux
  res.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  res.output = lastJsonLine(text);
  return res;
}

}  // namespace pcl_spinrec::bench
