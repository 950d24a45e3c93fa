#include "hil/runner/process.hpp"

#include <csignal>
#include <fcntl.h>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace hil::runner {

Child spawn(const std::vector<std::string>& argv, const std::string& name) {
  return spawn(argv, name, "", "");
}

namespace {

Child start(const std::vector<std::string>& argv, const std::string& name, const std::string& out_file,
            const std::string& err_file, bool piped) {
  int pipe_fd[2] = {-1, -1};
  if (piped && ::pipe2(pipe_fd, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed for " + name);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + name);
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) std::_Exit(127);  // parent already gone
    if (piped) {
      ::dup2(pipe_fd[1], STDOUT_FILENO);
      ::dup2(pipe_fd[1], STDERR_FILENO);
    }
    auto redirect = [](const std::string& file, int fd) {
      if (file.empty()) return;
      const int f = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (f >= 0) {
        ::dup2(f, fd);
        ::close(f);
      }
    };
    redirect(out_file, STDOUT_FILENO);
    redirect(err_file, STDERR_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    std::fprintf(stderr, "hil run: cannot start %s\n", argv[0].c_str());
    std::_Exit(127);
  }
  Child c;
  c.name = name;
  c.pid = pid;
  if (piped) {
    ::close(pipe_fd[1]);
    c.output_fd = pipe_fd[0];
    ::fcntl(c.output_fd, F_SETFL, ::fcntl(c.output_fd, F_GETFL) | O_NONBLOCK);
  }
  return c;
}

}  // namespace

Child spawn(const std::vector<std::string>& argv, const std::string& name, const std::string& out_file,
            const std::string& err_file) {
  return start(argv, name, out_file, err_file, false);
}

Child spawn_relayed(const std::vector<std::string>& argv, const std::string& name) {
  return start(argv, name, "", "", true);
}

Relay::~Relay() {
  for (auto& s : streams_) {
    if (s.fd >= 0) ::close(s.fd);
    if (s.log) std::fclose(s.log);
  }
}

void Relay::add(const Child& c, const std::string& log_file) {
  Stream s;
  s.name = c.name;
  s.fd = c.output_fd;
  if (!log_file.empty()) s.log = std::fopen(log_file.c_str(), "w");
  streams_.push_back(std::move(s));
}

std::size_t Relay::pump() {
  std::size_t moved = 0;
  char buf[4096];
  for (auto& s : streams_) {
    if (s.fd < 0) continue;
    for (;;) {
      const ssize_t n = ::read(s.fd, buf, sizeof buf);
      if (n > 0) {
        s.partial.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0) {  // the child closed its end (it exited)
        if (!s.partial.empty()) s.partial += '\n';
        ::close(s.fd);
        s.fd = -1;
      }
      break;
    }
    for (std::size_t nl; (nl = s.partial.find('\n')) != std::string::npos;) {
      const std::string line = s.partial.substr(0, nl);
      s.partial.erase(0, nl + 1);
      if (echo) std::fprintf(stderr, "%s\n", line.c_str());
      if (s.log) {
        std::fprintf(s.log, "%s\n", line.c_str());
        std::fflush(s.log);
      }
      s.lines.push_back(line);
      if (s.lines.size() > 50) s.lines.erase(s.lines.begin());
      ++moved;
    }
  }
  return moved;
}

const std::vector<std::string>& Relay::lines(const std::string& child) const {
  static const std::vector<std::string> none;
  for (const auto& s : streams_)
    if (s.name == child) return s.lines;
  return none;
}

bool poll(Child& c) {
  if (c.exited) return true;
  int st = 0;
  const pid_t r = ::waitpid(c.pid, &st, WNOHANG);
  if (r != c.pid) return false;
  c.exited = true;
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return true;
}

void terminate_all(std::vector<Child>& children, double grace_s) {
  for (auto& c : children)
    if (!poll(c)) ::kill(c.pid, SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  for (;;) {
    bool all = true;
    for (auto& c : children) all = poll(c) && all;
    if (all) return;
    if (std::chrono::steady_clock::now() > deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children)
    if (!poll(c)) {
      ::kill(c.pid, SIGKILL);
      int st = 0;
      ::waitpid(c.pid, &st, 0);
      c.exited = true;
      c.status = 128 + SIGKILL;
    }
}

}  // namespace hil::runner
