#include "jetsim/render/video.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "jetsim/common/error.hpp"
#include "jetsim/render/renderer.hpp"

extern char** environ;

namespace jetsim::render {

namespace {

std::string readLog(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

/// write() that never raises SIGPIPE in this process: the signal is blocked for the calling thread while
/// writing and a pending one is consumed afterwards.
bool writeAll(int fd, const std::uint8_t* data, std::size_t size) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  bool ok = true;
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  if (!ok) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

}  // namespace

std::pair<int, int> parseSize(const std::string& text) {
  const std::size_t x = text.find('x');
  auto number = [&](const std::string& s) {
    if (s.empty() || s.size() > 5 || s.find_first_not_of("0123456789") != std::string::npos)
      throwInputError("size '" + text + "'", "expected WIDTHxHEIGHT, e.g. 1280x720");
    return std::stoi(s);
  };
  if (x == std::string::npos) throwInputError("size '" + text + "'", "expected WIDTHxHEIGHT, e.g. 1280x720");
  const int w = number(text.substr(0, x)), h = number(text.substr(x + 1));
  checkRenderSize(w, h, "size '" + text + "'");
  return {w, h};
}

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, VideoSettings settings)
    : path_(path), width_(width), height_(height) {
  checkRenderSize(width, height, path);
  if (width % 2 != 0 || height % 2 != 0)
    throwInputError(path, "video size " + std::to_string(width) + "x" + std::to_string(height) +
                              " must have an even width and height (H.264 yuv420p)");
  if (!(settings.fps > 0.0 && settings.fps <= 240.0))
    throwInputError(path, "fps must be within (0, 240], got " + std::to_string(settings.fps));

  char log_template[] = "/tmp/jetsim-ffmpeg-XXXXXX";
  const int log_fd = mkstemp(log_template);
  if (log_fd < 0) throw std::runtime_error("video: cannot create a temporary file for ffmpeg's messages");
  log_path_ = log_template;

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    ::close(log_fd);
    throw std::runtime_error(std::string("video: pipe failed: ") + std::strerror(errno));
  }
  char fps[32], size[32], crf[16];
  std::snprintf(fps, sizeof fps, "%g", settings.fps);
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(crf, sizeof crf, "%d", settings.crf);
  std::vector<std::string> args = {
      settings.ffmpeg, "-hide_banner", "-nostdin",   "-loglevel", "error",         "-y",   "-f", "rawvideo",
      "-pix_fmt",      "rgba",         "-s",         size,        "-framerate",    fps,    "-i", "pipe:0",
      "-an",           "-c:v",         "libx264",    "-preset",   settings.preset, "-crf", crf,  "-pix_fmt",
      "yuv420p",       "-movflags",    "+faststart", "-f",        "mp4",           path};
  // -nostdin only stops ffmpeg's interactive keys; the input still comes from pipe:0.
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  const int rc = posix_spawnp(&pid_, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  ::close(log_fd);
  if (rc != 0) {
    ::close(fds[1]);
    std::remove(log_path_.c_str());
    pid_ = -1;
    throw std::runtime_error("video: cannot start '" + settings.ffmpeg + "': " + std::strerror(rc) +
                             " (install ffmpeg)");
  }
  fd_ = fds[1];
}

void VideoEncoder::add(const Image& frame) {
  if (fd_ < 0) throw std::runtime_error("video: " + path_ + ": the encoder is already finished");
  if (frame.width != width_ || frame.height != height_)
    throw std::invalid_argument("video: frame size differs from the video size");
  if (!writeAll(fd_, frame.rgba.data(), frame.rgba.size())) {
    ::close(fd_);
    fd_ = -1;
    std::string log;
    int status = 0;
    if (pid_ > 0) waitpid(pid_, &status, 0);
    pid_ = -1;
    log = readLog(log_path_);
    std::remove(log_path_.c_str());
    throw std::runtime_error("video: ffmpeg stopped while writing " + path_ + (log.empty() ? "" : ": " + log));
  }
  ++frames_;
}

void VideoEncoder::finish() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (pid_ <= 0) return;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  const std::string log = readLog(log_path_);
  std::remove(log_path_.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("video: ffmpeg failed writing " + path_ + (log.empty() ? "" : ": " + log));
}

VideoEncoder::~VideoEncoder() {
  try {
    finish();
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
  }
}

}  // namespace jetsim::render
