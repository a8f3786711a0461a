#include "process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <mutex>
#include <thread>

#include "client.hpp"

extern char** environ;

namespace jetsim::test {

struct ChildProcess::Impl {
  mutable std::mutex mutex;
  std::string output;
  bool eof = false;
  std::thread reader;
  int fd = -1;
};

ChildProcess::ChildProcess(const std::string& program, const std::vector<std::string>& args,
                           const std::vector<std::string>& env)
    : impl_(std::make_shared<Impl>()) {
  int pipefd[2];
  if (::pipe(pipefd) != 0) return;
  std::vector<std::string> argv_s = {program};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) env_s.emplace_back(*e);
  env_s.insert(env_s.end(), env.begin(), env.end());
  std::vector<char*> argv, envp;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  for (auto& s : env_s) envp.push_back(s.data());
  envp.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(pipefd[1], STDOUT_FILENO);
    ::dup2(pipefd[1], STDERR_FILENO);
    ::close(pipefd[0]);
    ::close(pipefd[1]);
    ::execve(program.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(pipefd[1]);
  impl_->fd = pipefd[0];
  impl_->reader = std::thread([impl = impl_] {
    char buf[4096];
    while (true) {
      const ssize_t n = ::read(impl->fd, buf, sizeof buf);
      if (n <= 0) break;
      std::lock_guard<std::mutex> lock(impl->mutex);
      impl->output.append(buf, static_cast<std::size_t>(n));
    }
    std::lock_guard<std::mutex> lock(impl->mutex);
    impl->eof = true;
  });
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  if (impl_->reader.joinable()) impl_->reader.join();
  if (impl_->fd >= 0) ::close(impl_->fd);
}

std::string ChildProcess::output() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->output;
}

bool ChildProcess::waitForOutput(const std::string& text, double timeout_s) const {
  return pollUntil(
             [&] {
               std::lock_guard<std::mutex> lock(impl_->mutex);
               return impl_->output.find(text) != std::string::npos || impl_->eof;
             },
             timeout_s) &&
         output().find(text) != std::string::npos;
}

void ChildProcess::signal(int sig) {
  if (pid_ > 0 && !reaped_) ::kill(pid_, sig);
}

bool ChildProcess::running() {
  if (pid_ <= 0 || reaped_) return false;
  const int r = ::waitpid(pid_, &status_, WNOHANG);
  if (r == pid_) reaped_ = true;
  return !reaped_;
}

int ChildProcess::wait(double timeout_s) {
  if (!pollUntil([&] { return !running(); }, timeout_s)) return -1;
  if (WIFEXITED(status_)) return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) return 128 + WTERMSIG(status_);
  return -1;
}

unsigned short listeningPort(const std::string& output) {
  const std::string key = "listening on http://";
  const auto at = output.find(key);
  if (at == std::string::npos) return 0;
  const auto colon = output.find(':', at + key.size());
  if (colon == std::string::npos) return 0;
  return static_cast<unsigned short>(std::atoi(output.c_str() + colon + 1));
}

long residentKiB(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

}  // namespace jetsim::test
