// Numbered PNG frames to an H.264 MP4 through Debian's ffmpeg command line
// (found on PATH, or VF_FFMPEG). A separate process, so a codec problem is
// an error message and never the end of the run; the MP4 is written to a
// temporary file and renamed, like every output.
#pragma once
#include <string>

namespace vf {

// The ffmpeg to run, or "" when there is none.
std::string findFfmpeg();

// Encodes `pattern` (a printf pattern such as DIR/frame_%04d.png, frames
// from 1) at `fps` into `mp4`. Throws BadInput with ffmpeg's last message
// line when it fails.
void encodeMp4(const std::string& ffmpeg, const std::string& pattern, double fps, const std::string& mp4);

}  // namespace vf
