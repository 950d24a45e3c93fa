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

Child spawn(const std::vector<std::string>& argv, const std::string& name, const std::string& out_file,
            const std::string& err_file) {
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed for " + name);
  if (pid == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) std::_Exit(127);  // parent already gone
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
  return c;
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
