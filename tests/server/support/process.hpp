// A child process of the test (the built `jetsim` program): started with arguments and extra environment,
// its stdout+stderr collected on a thread, signalled and waited for.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace jetsim::test {

class ChildProcess {
 public:
  /// Starts `program args...` with `env` ("NAME=value") added to the environment.
  ChildProcess(const std::string& program, const std::vector<std::string>& args,
               const std::vector<std::string>& env = {});
  ~ChildProcess();  // kills the child (SIGKILL) if it still runs
  int pid() const { return pid_; }
  std::string output() const;  ///< everything printed so far
  /// Polls until `text` appears in the output (true) or the timeout passes / the child exits (false).
  bool waitForOutput(const std::string& text, double timeout_s) const;
  void signal(int sig);
  /// Waits for the exit; returns the exit code, 128 + signal when killed, -1 on timeout.
  int wait(double timeout_s);
  bool running();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
  int pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
};

/// The port in "listening on http://HOST:PORT/" of `jetsim serve`'s output, 0 when absent.
unsigned short listeningPort(const std::string& output);

/// Resident set size of a process [KiB] (VmRSS in /proc/PID/status), 0 when unknown.
long residentKiB(int pid);

}  // namespace jetsim::test
