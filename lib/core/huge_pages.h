// Transparent huge pages for the ID buffer (view/cone_splat.h), which every
// cone writes a few rows a buffer's width apart: with 4 KiB pages nearly each
// row is another TLB entry, a 2 MiB page holds 64 rows of a 4096-wide buffer.
// Measured (docs/benchmarks.md): the splat of 1.36 M flies 0.245 → 0.211 s.
// The volume's dense samples were tried too and gained nothing measurable.
// Linux backs memory with huge pages on request when its mode is "madvise"
// (as here and on many distributions), so the request comes before the
// memory's first touch; elsewhere, or when refused, nothing changes.
#pragma once
#include <cstddef>

namespace vf {

// Asks for huge pages on the 2 MiB-aligned part of [p, p + bytes); regions
// under 4 MiB are left alone. Call before the memory's first write.
void adviseHugePages(void* p, size_t bytes);

}  // namespace vf
