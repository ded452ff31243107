// Writes DICOM test series with GDCM: a VoxelData (e.g. the chest CT read
// from LIDC2.mha) as one file per slice, in a chosen transfer syntax and
// pixel encoding, with file names and write order that carry no slice order.
// Per-slice edits make the malformed stacks the loader must refuse.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "volume/voxel_data.h"

namespace vf::test {

// The transfer syntaxes the fixture can write; allDicomSyntaxes() lists the
// lossless ones, whose values must come back exactly.
enum class DicomSyntax {
  ImplicitLittle,  // 1.2.840.10008.1.2
  ExplicitLittle,  // 1.2.840.10008.1.2.1
  ExplicitBig,     // 1.2.840.10008.1.2.2 (retired, still read)
  Deflated,        // 1.2.840.10008.1.2.1.99
  Rle,             // 1.2.840.10008.1.2.5
  JpegLossless,    // 1.2.840.10008.1.2.4.70 (process 14, selection value 1)
  JpegLs,          // 1.2.840.10008.1.2.4.80
  Jpeg2000,        // 1.2.840.10008.1.2.4.90
  JpegBaseline,    // 1.2.840.10008.1.2.4.50, lossy: 8-bit samples only
};
const char* syntaxName(DicomSyntax s);
std::vector<DicomSyntax> allDicomSyntaxes();

// One slice's header as written; `edit` may change any of it.
struct DicomSliceHeader {
  openvdb::math::Vec3d position;           // Image Position (Patient)
  openvdb::math::Vec3d row, column;        // Image Orientation (Patient): directions of +x and +y
  std::array<double, 2> pixelSpacing{};    // DICOM order: between rows, between columns
  unsigned rows = 0, columns = 0;
  unsigned samples = 1;                    // 3: RGB copies of the value
  bool skip = false;                       // leave this slice out
  int instanceNumber = 0;
};

struct DicomSeriesSpec {
  std::string dir;                   // written into (created)
  std::string seriesUid = "1.2.826.0.1.3680043.10.1011.1";
  std::string studyUid = "1.2.826.0.1.3680043.10.1011.0";
  std::string description = "fixture";
  std::string modality = "CT";
  int seriesNumber = 1;
  DicomSyntax syntax = DicomSyntax::ExplicitLittle;
  // Pixel encoding: stored = (value - intercept) / slope, which must be an
  // integer within the stored bits for the values written.
  unsigned bitsAllocated = 16, bitsStored = 16;
  bool isSigned = false;
  double slope = 1.0, intercept = 0.0;
  uint64_t seed = 1;                 // file names and write order
  std::function<void(size_t slice, DicomSliceHeader&)> edit;
};

// Writes every slice of v as its own file (names random, write order
// reversed then shuffled) and returns the paths in slice order.
std::vector<std::string> writeDicomSeries(const VoxelData& v, const DicomSeriesSpec& spec);

// A DICOM object without pixel data (a Basic Text SR), the kind a loader must
// skip, in series `seriesUid`.
void writeDicomReport(const std::string& path, const std::string& seriesUid, int seriesNumber);

// The whole volume as one Enhanced CT multi-frame file, written by GDCM,
// which places each frame in the Per-frame Functional Groups. 16-bit
// samples, signed when `isSigned`, no rescale.
void writeDicomMultiFrame(const VoxelData& v, const std::string& path, bool isSigned);

// The first `slices` slices of v (a slab, to keep per-syntax tests small).
VoxelData slabOf(const VoxelData& v, size_t slices);

}  // namespace vf::test
