// DICOM input, read with GDCM (docs/dicom.md): a folder searched
// recursively, a DICOMDIR, a single file or a multi-frame file. A folder may
// hold several series; listDicomSeries() says what is there, loadDicom()
// stacks one series into a volume.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/limits.h"
#include "volume/loaders/loaders.h"

namespace vf {

struct DicomSeries {
  std::string uid;          // SeriesInstanceUID
  std::string modality;     // CT, MR, RTDOSE, SR, ...
  std::string description;  // SeriesDescription
  int number = 0;           // SeriesNumber (0 when absent)
  size_t files = 0;
  std::array<size_t, 3> dims{0, 0, 0};  // columns, rows, slices (frames)
  std::vector<std::string> syntaxes;    // transfer syntax names, as found
  bool volume = false;                  // loadable as a volume
  std::string note;                     // why not, when volume is false
};

struct DicomListing {
  std::vector<DicomSeries> series;  // in the order of the 1-based index `series` uses
  size_t nonDicomFiles = 0;         // files in the folder that are not DICOM (skipped)
};

// True for input the DICOM loader reads: a folder, a file named DICOMDIR,
// a .dcm file, or a file with the DICM magic at byte 128.
bool isDicomInput(const std::string& path);

// `limits` bound what GDCM's reader (in a child process) may allocate.
DicomListing listDicomSeries(const std::string& path, const ResourceLimits& limits);

// Loads the series chosen by options.series (a SeriesInstanceUID or a
// 1-based index into listDicomSeries), or the only volume series when empty.
VoxelData loadDicom(const std::string& path, const LoadOptions& options);

// One line per series for messages and `volumeflies info`.
std::string describeSeries(const DicomSeries& s, size_t index);

// What `volumeflies info` prints before loading DICOM input: one indented
// line per series, and when `series` is empty but several series are
// volumes, how to choose one (then `choiceNeeded` is set).
std::string dicomListingText(const DicomListing& l, const std::string& series, bool& choiceNeeded);

}  // namespace vf
