#pragma once
// A background process for the node's integration test (roscore, the node, rosbag play): started
// in its own process group, so stopping it also stops whatever it started (roscore's children).
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

namespace arbor::test {

class ChildProcess {
 public:
  /// Runs `argv` with its output in `log` (appended).
  ChildProcess(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = fork();
    if (pid_ == 0) {
      setpgid(0, 0);
      if (FILE* f = std::freopen(log.c_str(), "a", stdout)) (void)f;
      dup2(fileno(stdout), fileno(stderr));
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    if (pid_ > 0) setpgid(pid_, pid_);  // also here: a stop() right after the fork must reach the group
  }
  ~ChildProcess() { stop(SIGKILL, std::chrono::seconds(0)); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  bool running() {
    if (!started() || exited_) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) finish(status);
    return !exited_;
  }
  /// Waits up to `timeout` for the process to end; true when it did.
  bool wait_for(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return true;
  }
  /// Sends `sig` to the process group, waits up to `grace`, then kills what is left.
  void stop(int sig, std::chrono::milliseconds grace) {
    if (!running()) return;
    kill(-pid_, sig);
    if (!wait_for(grace)) {
      kill(-pid_, SIGKILL);
      int status = 0;
      if (waitpid(pid_, &status, 0) == pid_) finish(status);
    }
  }
  /// The exit code, -1 while running or after a signal.
  int exit_code() const { return exit_code_; }

 private:
  void finish(int status) {
    exited_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
};

}  // namespace arbor::test
