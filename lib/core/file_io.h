// Whole-file reads with user-facing errors, and outputs that appear
// atomically: data goes to a temporary file beside the target and is renamed
// only once complete, so a failure never leaves a half-written file.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace vf {

std::vector<uint8_t> readFileBytes(const std::string& path);
std::string readFileText(const std::string& path);

// Calls write(tempPath), then renames tempPath to path. If write throws, the
// temporary file is removed and the exception propagates.
void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tempPath)>& write);
void writeFileAtomically(const std::string& path, const std::string& contents);

// Directory part of a path ("" for a bare name) and joining relative paths.
std::string directoryOf(const std::string& path);
std::string resolveRelative(const std::string& baseDir, const std::string& path);

}  // namespace vf
