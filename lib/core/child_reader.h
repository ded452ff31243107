// Runs a third-party file reader (OpenVDB's, GDCM's) in a forked child
// process, so that a crash, an assertion or a runaway allocation inside the
// library on a corrupt file ends the child and becomes a one-line bad-input
// error, not the end of the run (docs/robustness.md). The child writes its
// result back through a pipe as bytes the caller serialises.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "core/limits.h"

namespace vf {

// What a reader in the child may allocate: `factor` times the input's size,
// at least `floor`, at most limits' --max-memory.
uint64_t childReadBudget(uint64_t inputBytes, uint64_t factor, uint64_t floor, const ResourceLimits& limits);

// Runs `read` in a child whose address space may grow by `budget` bytes (the
// cap is off under AddressSanitizer, which reserves terabytes of shadow) and
// whose stderr is discarded (libraries print warnings and assertion text
// there). Returns what `read` returned. A vf::Error thrown by `read` comes
// back with its kind and message; std::bad_alloc becomes BadInput "<path>:
// <reader> asked for more than <budget> ...; the file is corrupt"; a crash or
// an exit without a reply becomes BadInput "<path>: <reader> failed on it
// (<signal>); the file is corrupt". `reader` reads like "cannot read VDB
// file: OpenVDB's reader".
//
// The child must not use TBB's thread pool (its workers do not survive the
// fork); the readers it runs are serial.
//
// A child that stops is killed and the read tried once more; a second stop
// is BadInput "<path>: <reader> stopped twice (<why>); the file is
// corrupt or the reader is stuck". A fork from a threaded process can leave
// the child waiting forever on a lock another thread held at the fork (seen
// under AddressSanitizer, whose allocator in GCC 12 has no fork handler), so
// a stuck child is a race worth one retry, never a hang of the run.
struct ChildDeadline {
  double stallSeconds = 30;       // no CPU time used and no byte sent for this long
  double totalSeconds = 600;      // in all, for a reader spinning on a lock
  // Two minutes plus a second per 4 MiB of input: OpenVDB and GDCM read
  // hundreds of MB/s, so only a stuck or pathological read comes near it.
  static ChildDeadline forInput(uint64_t inputBytes);
};

std::string readInChild(const std::string& path, const std::string& reader, uint64_t budget,
                        const std::function<std::string()>& read, const ChildDeadline& deadline);

// Called in every child right after the fork; the fuzz targets use it to
// detach libFuzzer's crash handling, so that a crash the parent survives is
// not reported as a finding. Null by default.
extern void (*childReaderForkHook)();

}  // namespace vf
