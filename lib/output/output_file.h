// Where an output really goes, and the one way outputs are written.
//
// Every output is written to a temporary file beside its target and renamed
// over it only when complete (core/file_io.h), so an existing file is
// replaced only on success and an interrupted run (Ctrl-C) leaves no
// half-written file. A symbolic link is written through, not replaced: the
// file it points at (following chains of links, relative to each link's
// folder) is replaced atomically and the link stays. An output that is one of
// the run's inputs (the same file by path, link or hard link) is refused
// before any work starts.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace vf {

// The file a write to `path` replaces: `path` itself, or the final target of
// the symbolic links it names.
std::string outputTarget(const std::string& path);

// BadInput "<output>: is the input <input>; choose another output name"
// when output names the same file as one of inputs.
void refuseOverwritingInputs(const std::string& output, const std::vector<std::string>& inputs);

// writeAtomically(outputTarget(path), write), and an interrupt that arrives
// while write runs removes the temporary file instead of renaming it.
void writeOutputFile(const std::string& path, const std::function<void(const std::string& tempPath)>& write);
// writeOutputFile of bytes already made (an SVG's text, a PDF).
void writeOutputBytes(const std::string& path, const std::string& bytes);

}  // namespace vf
