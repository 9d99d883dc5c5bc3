// A placekb child process whose stdout and stderr the test reads WHILE it runs (pipes, or a
// pseudo-terminal for stderr), for the tests of streaming output, progress and signals.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "tests/test_support.h"

extern char** environ;

namespace placekb::test {

class Child {
 public:
  // argv[0] is the program. env: extra "NAME=value" entries. stderr_tty: stderr goes to a
  // pseudo-terminal (check tty_ok() afterwards: a machine may have none).
  explicit Child(const std::vector<std::string>& argv, const std::vector<std::string>& env = {},
                 bool stderr_tty = false) {
    int out[2], err[2];
    REQUIRE(pipe(out) == 0);
    if (stderr_tty) {
      int master = -1, slave = -1;
      if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) {
        close(out[0]);
        close(out[1]);
        return;  // tty_ok() is false
      }
      err[0] = master;
      err[1] = slave;
    } else {
      REQUIRE(pipe(err) == 0);
    }
    tty_ok_ = true;
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    std::vector<std::string> envs;
    for (char** e = environ; *e; ++e) envs.emplace_back(*e);
    for (const auto& e : env) envs.push_back(e);
    std::vector<char*> envp;
    for (auto& e : envs) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, out[1], 1);
    posix_spawn_file_actions_adddup2(&fa, err[1], 2);
    posix_spawn_file_actions_addclose(&fa, out[0]);
    posix_spawn_file_actions_addclose(&fa, err[0]);
    int rc = posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), envp.data());
    posix_spawn_file_actions_destroy(&fa);
    close(out[1]);
    close(err[1]);
    out_fd_ = out[0];
    err_fd_ = err[0];
    REQUIRE(rc == 0);
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) close(out_fd_);
    if (err_fd_ >= 0) close(err_fd_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool tty_ok() const { return tty_ok_; }

  // Reads what arrives until pred() holds (true), both streams end, or timeout (false).
  bool read_until(const std::function<bool()>& pred, double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!pred()) {
      if (out_fd_ < 0 && err_fd_ < 0) return false;
      if (std::chrono::steady_clock::now() > end) return false;
      pump(50);
    }
    return true;
  }

  // Is it still running? (Reaps it when it has ended.)
  bool running() {
    if (reaped_) return false;
    int st = 0;
    pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      reaped_ = true;
      status_ = st;
      return false;
    }
    return true;
  }

  void signal(int sig) { REQUIRE(kill(pid_, sig) == 0); }

  // Reads both streams to their end, then waits: the exit code, or 128 + the signal.
  int wait(double timeout_s = 600) {
    read_until([] { return false; }, timeout_s);
    if (!reaped_) {
      REQUIRE(waitpid(pid_, &status_, 0) == pid_);
      reaped_ = true;
    }
    if (WIFEXITED(status_)) return WEXITSTATUS(status_);
    return 128 + WTERMSIG(status_);
  }

  std::string out, err;  // everything read so far

 private:
  void pump(int ms) {
    pollfd fds[2];
    int n = 0;
    if (out_fd_ >= 0) fds[n++] = {out_fd_, POLLIN, 0};
    if (err_fd_ >= 0) fds[n++] = {err_fd_, POLLIN, 0};
    if (poll(fds, static_cast<nfds_t>(n), ms) <= 0) return;
    for (int i = 0; i < n; ++i) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[65536];
      ssize_t got = read(fds[i].fd, buf, sizeof buf);
      int& fd = fds[i].fd == out_fd_ ? out_fd_ : err_fd_;
      std::string& text = fds[i].fd == out_fd_ ? out : err;
      if (got > 0) {
        text.append(buf, static_cast<size_t>(got));
      } else if (got == 0 || errno != EINTR) {  // EOF (EIO on a pty whose child is gone)
        close(fd);
        fd = -1;
      }
    }
  }

  pid_t pid_ = -1;
  int out_fd_ = -1, err_fd_ = -1;
  bool tty_ok_ = false;
  bool reaped_ = false;
  int status_ = 0;
};

}  // namespace placekb::test
