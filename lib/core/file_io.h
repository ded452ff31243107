// Whole-file reads with user-facing errors, and outputs that appear
// atomically: data goes to a temporary file beside the target and is renamed
// only once complete, so a failure never leaves a half-written file.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/limits.h"

namespace vf {

// Only regular files are read: a device (/dev/zero), FIFO, socket or
// directory is refused as such before anything is opened, since reading
// one could block or never end. A file larger than limits.maxMemory is
// refused before it is read.
std::vector<uint8_t> readFileBytes(const std::string& path, const ResourceLimits& limits);
// Small text files (scenes, .desc headers): the default limits unless given.
std::string readFileText(const std::string& path, const ResourceLimits& limits = {});
// Throws BadInput unless `path` is an existing regular file (following
// symbolic links); says which of missing/directory/device/FIFO it is.
void requireRegularFile(const std::string& path);

// Calls write(tempPath), then renames tempPath to path. If write throws, the
// temporary file is removed and the exception propagates.
void writeAtomically(const std::string& path,
                     const std::function<void(const std::string& tempPath)>& write);
void writeFileAtomically(const std::string& path, const std::string& contents);

// Directory part of a path ("" for a bare name) and joining relative paths.
std::string directoryOf(const std::string& path);
std::string resolveRelative(const std::string& baseDir, const std::string& path);

// A data file named inside a header (MHD ElementDataFile, NRRD "data file",
// .desc "file"): resolved relative to the header's folder and, unless
// allowOutside, confined to that folder's tree (after resolving symbolic
// links). A header is untrusted input, so a name that leaves the tree is
// refused before the file is looked at, with a message that says nothing
// about it but names the option that allows it; the resolved file must then
// be a regular file. `where` locates the reference ("header line 7").
std::string resolveDataFile(const std::string& header, const std::string& where,
                            const std::string& name, bool allowOutside);

}  // namespace vf
