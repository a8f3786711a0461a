// MP4 video (H.264, yuv420p, faststart: plays in browsers) written by an `ffmpeg` subprocess that reads raw
// RGBA frames on its standard input. A subprocess keeps libx264's GPL out of the jetsim binary
// (stack-notes §8) and costs about the same as in-process encoding at these sizes.
#pragma once

#include <string>

#include <sys/types.h>

#include "jetsim/render/image.hpp"

namespace jetsim::render {

struct VideoSettings {
  double fps = 30.0;
  int crf = 20;                     ///< x264 constant rate factor (lower: better, larger)
  std::string preset = "veryfast";  ///< x264 preset
  std::string ffmpeg = "ffmpeg";    ///< program, looked up in PATH
};

/// "WIDTHxHEIGHT" → (width, height); throws InputError for anything else or sizes outside 16…4096.
std::pair<int, int> parseSize(const std::string& text);

class VideoEncoder {
 public:
  /// Starts ffmpeg writing `path`. Width and height must be even (yuv420p); throws InputError otherwise and
  /// std::runtime_error when ffmpeg cannot be started.
  VideoEncoder(const std::string& path, int width, int height, VideoSettings settings = {});
  ~VideoEncoder();  ///< finishes the file if finish() was not called (errors are then only printed)
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Appends one frame (must be width×height). Throws std::runtime_error when ffmpeg has gone away.
  void add(const Image& frame);
  /// Closes the pipe and waits for ffmpeg; throws std::runtime_error (with ffmpeg's messages) on failure.
  void finish();
  long frames() const { return frames_; }

 private:
  std::string path_, log_path_;
  int width_ = 0, height_ = 0;
  int fd_ = -1;
  pid_t pid_ = -1;
  long frames_ = 0;
};

}  // namespace jetsim::render
