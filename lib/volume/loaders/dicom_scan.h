// Finds the DICOM files of an input (folder, DICOMDIR or file), reads their
// headers (not their pixels) with GDCM and groups them into series. Shared by
// the series listing and the loader; includes no GDCM header.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "volume/loaders/dicom.h"

namespace vf::dicom {

using Vec3 = openvdb::math::Vec3d;

// The geometry and value mapping of one frame (a single-frame file's only
// frame, or one frame of a multi-frame file).
struct Frame {
  std::string file;
  unsigned index = 0;  // frame within its file
  bool hasPosition = false, hasOrientation = false, hasSpacing = false;
  Vec3 position{0, 0, 0}, row{0, 0, 0}, column{0, 0, 0};  // row: direction of +column index
  std::array<double, 2> pixelSpacing{0, 0};               // DICOM order: between rows, between columns
  double slope = 1.0, intercept = 0.0;
};

struct FileHeader {
  std::string path;
  std::string sopClass, modality, seriesUid, description, syntax, photometric;
  int seriesNumber = 0;
  unsigned rows = 0, columns = 0, frames = 1, samples = 1;
  unsigned bitsAllocated = 0, bitsStored = 0, pixelRepresentation = 0;
  bool image = false;               // has an Image Pixel module (Rows, Columns, Bits Allocated)
  bool encapsulated = false;        // compressed pixel data (fragments) or a deflated data set
  std::string geometryProblem;      // why its frames have no usable positions, if so
  std::vector<Frame> frameGeometry;       // one per frame
};

struct Series {
  DicomSeries info;
  std::vector<FileHeader> files;
};

struct Scan {
  std::string input;
  std::vector<Series> series;
  size_t nonDicomFiles = 0;
};

// Throws BadInput naming `path` when it holds no DICOM file at all.
Scan scanInput(const std::string& path);

// Silences GDCM's own multi-line warnings: problems reach the user as our
// one-line errors instead.
void quietGdcm();

}  // namespace vf::dicom
