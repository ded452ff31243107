// DICOM loader: picks one series of the scanned input, orders its frames
// along the slice normal, refuses stacks that are not a regular grid, and
// decodes the pixels with GDCM (every codec of the Debian build: docs/dicom.md).
//
// Order and spacing come from Image Position (Patient) projected on the
// normal of Image Orientation (Patient), never from file names, Instance
// Number or Slice Thickness. Values are stored samples masked to Bits Stored,
// sign-extended when Pixel Representation is 1, then Rescale Slope/Intercept
// (CT: Hounsfield units); they are normalised over the stored bits' range
// through the rescale, like every integer format of the project.
#include "volume/loaders/dicom.h"

#include <gdcmImage.h>
#include <gdcmImageReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/child_reader.h"
#include "core/error.h"
#include "volume/loaders/dicom_scan.h"

namespace vf {

using dicom::FileHeader;
using dicom::Frame;
using dicom::Series;
using dicom::Vec3;

namespace {

// Positions and directions come as decimal strings of at most 16
// characters, so equal geometry written by different software agrees to
// about 1e-6 relative; these tolerances sit well above that and well below
// anything a scanner does on purpose.
constexpr double kDirectionTolerance = 1e-4;  // unit-vector components
constexpr double kSpacingTolerance = 1e-4;    // relative, pixel spacing
constexpr double kStepTolerance = 0.05;       // relative to the median slice step
constexpr double kShearTolerance = 0.01;      // in-plane drift per step, relative to the step

std::string num(double d) {
  std::ostringstream o;
  o.precision(6);
  o << d;
  return o.str();
}

std::string vec(const Vec3& v) { return num(v[0]) + "\\" + num(v[1]) + "\\" + num(v[2]); }

std::string fileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// Where a frame came from, for messages: the file, and the frame when the
// file holds several.
std::string where(const Frame& f, const FileHeader* h = nullptr) {
  return fileName(f.file) + (h && h->frames > 1 ? " frame " + std::to_string(f.index + 1) : "");
}

size_t chooseSeries(const std::string& path, const dicom::Scan& scan, const std::string& wanted) {
  auto listing = [&] {
    std::string s;
    for (size_t i = 0; i < scan.series.size(); ++i)
      s += (i ? "; " : "") + describeSeries(scan.series[i].info, i + 1);
    return s;
  };
  if (!wanted.empty()) {
    const bool isIndex = std::all_of(wanted.begin(), wanted.end(), [](unsigned char c) { return std::isdigit(c); });
    if (isIndex) {
      const unsigned long i = std::strtoul(wanted.c_str(), nullptr, 10);
      if (i >= 1 && i <= scan.series.size()) return i - 1;
      badInput(path, "series " + wanted + " does not exist: there " +
                         (scan.series.size() == 1 ? "is 1 series" : "are " + std::to_string(scan.series.size()) + " series") +
                         ": " + listing());
    }
    for (size_t i = 0; i < scan.series.size(); ++i)
      if (scan.series[i].info.uid == wanted) return i;
    badInput(path, "no series has SeriesInstanceUID " + wanted + "; found: " + listing());
  }
  std::vector<size_t> volumes;
  for (size_t i = 0; i < scan.series.size(); ++i)
    if (scan.series[i].info.volume) volumes.push_back(i);
  if (volumes.empty()) badInput(path, "holds no series that is a volume: " + listing());
  if (volumes.size() > 1)
    badInput(path, "holds " + std::to_string(volumes.size()) +
                       " image series; choose one with series = \"UID\" or its index (volumeflies info lists them): " +
                       listing());
  return volumes[0];
}

// Index axes and grid of a series: frames in order along the normal.
struct Stack {
  std::vector<const Frame*> order;  // slice k's frame
  Vec3 row, column, normal;
  std::array<double, 2> pixelSpacing{};
  double step = 1.0;
};

// Every frame of the series, with the header of each frame's file for
// messages; frames of another size than the first file's cannot share a grid.
std::vector<const Frame*> seriesFrames(const std::string& path, const Series& s,
                                       std::map<std::string, const FileHeader*>& headerOf) {
  std::vector<const Frame*> frames;
  const FileHeader& first = s.files.front();
  for (const FileHeader& h : s.files) {
    headerOf[h.path] = &h;
    if (h.rows != first.rows || h.columns != first.columns)
      badInput(path, "mixed dimensions in series " + s.info.uid + ": " + fileName(h.path) + " is " +
                         std::to_string(h.columns) + " x " + std::to_string(h.rows) + ", " +
                         fileName(first.path) + " is " + std::to_string(first.columns) + " x " +
                         std::to_string(first.rows));
    for (const Frame& f : h.frameGeometry) frames.push_back(&f);
  }
  return frames;
}

// The in-plane axes and pixel spacing every frame must share, from the first.
Stack planeOf(const Frame& f0) {
  Stack st;
  st.row = f0.row;
  st.column = f0.column;
  st.pixelSpacing = f0.pixelSpacing;
  if (std::abs(st.row.length() - 1) > 1e-3 || std::abs(st.column.length() - 1) > 1e-3 ||
      std::abs(st.row.dot(st.column)) > 1e-3)
    badInput(f0.file, "Image Orientation (Patient) " + vec(st.row) + "\\" + vec(st.column) +
                          " is not two perpendicular unit vectors");
  st.row.normalize();
  st.column.normalize();
  st.normal = st.row.cross(st.column);
  st.normal.normalize();
  if (!(st.pixelSpacing[0] > 0 && st.pixelSpacing[1] > 0))
    badInput(f0.file, "Pixel Spacing " + num(st.pixelSpacing[0]) + "\\" + num(st.pixelSpacing[1]) +
                          " must be positive");
  return st;
}

void checkSamePlane(const std::string& path, const Series& s, const std::vector<const Frame*>& frames,
                    const std::map<std::string, const FileHeader*>& headerOf, const Stack& st) {
  const Frame& f0 = *frames.front();
  auto at = [&](const Frame& f) { return where(f, headerOf.at(f.file)); };
  for (const Frame* f : frames) {
    const Vec3 r = f->row / f->row.length(), c = f->column / f->column.length();
    if ((r - st.row).length() > kDirectionTolerance || (c - st.column).length() > kDirectionTolerance)
      badInput(path, "inconsistent orientation in series " + s.info.uid + ": " + at(*f) +
                         " has Image Orientation (Patient) " + vec(f->row) + "\\" + vec(f->column) + ", " +
                         at(f0) + " has " + vec(f0.row) + "\\" + vec(f0.column));
    for (int i = 0; i < 2; ++i)
      if (std::abs(f->pixelSpacing[i] - st.pixelSpacing[i]) > kSpacingTolerance * st.pixelSpacing[i])
        badInput(path, "inconsistent pixel spacing in series " + s.info.uid + ": " + at(*f) +
                           " has Pixel Spacing " + num(f->pixelSpacing[0]) + "\\" + num(f->pixelSpacing[1]) + ", " +
                           at(f0) + " has " + num(st.pixelSpacing[0]) + "\\" + num(st.pixelSpacing[1]));
  }
}

// The distance along the normal between neighbouring slices; two slices in
// one place, or a step that also moves across the plane (gantry tilt), leave
// no regular grid.
std::vector<double> sliceSteps(const std::string& path, const Series& s, const Stack& st,
                               const std::map<std::string, const FileHeader*>& headerOf) {
  const std::vector<const Frame*>& frames = st.order;
  const Vec3& normal = st.normal;
  auto at = [&](const Frame& f) { return where(f, headerOf.at(f.file)); };
  std::vector<double> steps;
  for (size_t k = 0; k + 1 < frames.size(); ++k) {
    const Frame& a = *frames[k];
    const Frame& b = *frames[k + 1];
    const Vec3 d = b.position - a.position;
    const double along = d.dot(normal);
    if (along < 1e-3)
      badInput(path, "two slices at the same position in series " + s.info.uid + ": " + at(a) + " and " + at(b) +
                         " both lie at " + num(a.position.dot(normal)) + " mm along the slice normal");
    const double across = (d - normal * along).length();
    if (across > kShearTolerance * along + 1e-3)
      badInput(path, "gantry tilt (sheared stack) in series " + s.info.uid + ": from " + at(a) + " to " + at(b) +
                         " the position moves " + num(along) + " mm along the slice normal and " + num(across) +
                         " mm across it; resample the series to an untilted grid first");
    steps.push_back(along);
  }
  return steps;
}

// Steps must all be the median one; a step of a whole number of medians is
// reported as missing slices (all such gaps in one message), any other as
// uneven spacing.
void checkEvenSteps(const std::string& path, const Series& s, const Stack& st, const std::vector<double>& steps) {
  const std::vector<const Frame*>& frames = st.order;
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<std::string> missing;
  size_t missingCount = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    const double ratio = steps[k] / median;
    if (std::abs(ratio - 1.0) <= kStepTolerance) continue;
    const double s0 = frames[k]->position.dot(st.normal), s1 = frames[k + 1]->position.dot(st.normal);
    const long gaps = std::lround(ratio);
    if (gaps >= 2 && std::abs(ratio - double(gaps)) <= kStepTolerance * double(gaps)) {
      std::string at;
      for (long j = 1; j < gaps && j <= 3; ++j) at += (j > 1 ? ", " : "") + num(s0 + (s1 - s0) * double(j) / double(gaps));
      if (gaps > 4) at += ", ... " + num(s0 + (s1 - s0) * double(gaps - 1) / double(gaps));
      missingCount += static_cast<size_t>(gaps - 1);
      missing.push_back(std::to_string(gaps - 1) + " between " + where(*frames[k]) + " (" + num(s0) + " mm) and " +
                        where(*frames[k + 1]) + " (" + num(s1) + " mm), expected at " + at + " mm");
      continue;
    }
    badInput(path, "uneven slice spacing in series " + s.info.uid + ": " + num(steps[k]) + " mm from " +
                       where(*frames[k]) + " (" + num(s0) + " mm along the normal) to " + where(*frames[k + 1]) +
                       " (" + num(s1) + " mm), but " + num(median) + " mm between most slices");
  }
  if (missing.empty()) return;
  std::string all;
  for (size_t i = 0; i < missing.size() && i < 5; ++i) all += (i ? "; " : "") + missing[i];
  if (missing.size() > 5) all += "; and " + std::to_string(missing.size() - 5) + " more gaps";
  badInput(path, "missing slices in series " + s.info.uid + " (" + std::to_string(missingCount) + " of a " +
                     num(median) + " mm step): " + all);
}

Stack stackFrames(const std::string& path, const Series& s) {
  std::map<std::string, const FileHeader*> headerOf;
  std::vector<const Frame*> frames = seriesFrames(path, s, headerOf);
  Stack st = planeOf(*frames.front());
  checkSamePlane(path, s, frames, headerOf, st);
  const Vec3 normal = st.normal;
  std::stable_sort(frames.begin(), frames.end(), [&](const Frame* a, const Frame* b) {
    return a->position.dot(normal) < b->position.dot(normal);
  });
  st.order = frames;
  // One slice has no step; its thickness only matters for the window's
  // aspect, so a unit step is as good as any.
  if (frames.size() == 1) return st;
  checkEvenSteps(path, s, st, sliceSteps(path, s, st, headerOf));
  st.step = (frames.back()->position.dot(normal) - frames.front()->position.dot(normal)) /
            double(frames.size() - 1);
  return st;
}

ScalarType storedType(const FileHeader& h) {
  const bool s = h.pixelRepresentation == 1;
  switch (h.bitsAllocated) {
    case 8: return s ? ScalarType::Int8 : ScalarType::UInt8;
    case 16: return s ? ScalarType::Int16 : ScalarType::UInt16;
    case 32: return s ? ScalarType::Int32 : ScalarType::UInt32;
    default:
      badInput(h.path, "Bits Allocated " + std::to_string(h.bitsAllocated) +
                           " is not supported (8, 16 or 32 bits per grey-scale sample)");
  }
}

// The stored samples' range, through a frame's rescale.
std::array<double, 2> rescaledRange(const FileHeader& h, const Frame& f) {
  const unsigned bits = h.bitsStored > 0 && h.bitsStored <= h.bitsAllocated ? h.bitsStored : h.bitsAllocated;
  const double lo = h.pixelRepresentation == 1 ? -std::ldexp(1.0, int(bits) - 1) : 0.0;
  const double hi = h.pixelRepresentation == 1 ? std::ldexp(1.0, int(bits) - 1) - 1.0 : std::ldexp(1.0, int(bits)) - 1.0;
  const double a = lo * f.slope + f.intercept, b = hi * f.slope + f.intercept;
  return {std::min(a, b), std::max(a, b)};
}

// Stored sample `i` of a decoded buffer, masked to the bits GDCM says are
// pixel data (the rest may hold overlays) and sign-extended.
struct SampleDecoder {
  unsigned bytes = 2, shift = 0;
  uint32_t mask = 0xffff;
  bool isSigned = false;
  unsigned bits = 16;

  explicit SampleDecoder(const gdcm::PixelFormat& pf) {
    bytes = pf.GetBitsAllocated() / 8;
    bits = pf.GetBitsStored();
    if (bits == 0 || bits > pf.GetBitsAllocated()) bits = pf.GetBitsAllocated();
    const unsigned top = pf.GetHighBit() + 1u;
    shift = top >= bits ? top - bits : 0;
    mask = bits >= 32 ? 0xffffffffu : (uint32_t(1) << bits) - 1;
    isSigned = pf.GetPixelRepresentation() == 1;
  }
  double operator()(const char* buf, size_t i) const {
    uint32_t raw = 0;
    const unsigned char* p = reinterpret_cast<const unsigned char*>(buf) + i * bytes;
    for (unsigned b = 0; b < bytes; ++b) raw |= uint32_t(p[b]) << (8 * b);  // GDCM hands out little-endian samples
    raw = (raw >> shift) & mask;
    if (isSigned && bits < 32 && (raw >> (bits - 1)) & 1u) return double(int64_t(raw) - (int64_t(1) << bits));
    if (isSigned && bits == 32) return double(int32_t(raw));
    return double(raw);
  }
};

// GDCM reads a file whose native (uncompressed) pixel data stops early
// without complaint, padding the rest, so the element's declared length is
// checked against the file: the last Pixel Data tag in any of the three
// native encodings whose length covers the image.
void checkNativeLength(const FileHeader& h, size_t need) {
  std::ifstream in(h.path, std::ios::binary);
  const std::vector<unsigned char> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto le32 = [&](size_t i) { return uint64_t(b[i]) | uint64_t(b[i + 1]) << 8 | uint64_t(b[i + 2]) << 16 | uint64_t(b[i + 3]) << 24; };
  auto be32 = [&](size_t i) { return uint64_t(b[i + 3]) | uint64_t(b[i + 2]) << 8 | uint64_t(b[i + 1]) << 16 | uint64_t(b[i]) << 24; };
  auto isOwOb = [&](size_t i) { return b[i] == 'O' && (b[i + 1] == 'W' || b[i + 1] == 'B') && b[i + 2] == 0 && b[i + 3] == 0; };
  for (size_t p = b.size() >= 12 ? b.size() - 12 : 0; p-- > 0;) {
    uint64_t length = 0, header = 0;
    if (b[p] == 0xe0 && b[p + 1] == 0x7f && b[p + 2] == 0x10 && b[p + 3] == 0x00) {
      if (isOwOb(p + 4)) length = le32(p + 8), header = 12;
      else length = le32(p + 4), header = 8;
    } else if (b[p] == 0x7f && b[p + 1] == 0xe0 && b[p + 2] == 0x00 && b[p + 3] == 0x10 && isOwOb(p + 4)) {
      length = be32(p + 8), header = 12;
    }
    if (header == 0 || length < need || length == 0xffffffffu) continue;
    if (p + header + length > b.size())
      badInput(h.path, "pixel data truncated: the file ends " + std::to_string(p + header + length - b.size()) +
                           " bytes before the end of its " + std::to_string(length) + "-byte Pixel Data (" +
                           std::to_string(h.columns) + " x " + std::to_string(h.rows) + " x " +
                           std::to_string(h.frames) + " samples of " + std::to_string(h.bitsAllocated) + " bits)");
    return;
  }
}

void decodeFile(const FileHeader& h, const std::map<std::pair<std::string, unsigned>, size_t>& sliceOf,
                VoxelData& v) {
  // Before GDCM reads the pixels: a native file cut short is caught here.
  if (!h.encapsulated && h.bitsAllocated % 8 == 0)
    checkNativeLength(h, size_t(h.rows) * h.columns * h.frames * h.samples * (h.bitsAllocated / 8));
  gdcm::ImageReader reader;
  reader.SetFileName(h.path.c_str());
  if (!reader.Read()) badInput(h.path, "cannot read the image (truncated or corrupt file)");
  const gdcm::Image& img = reader.GetImage();
  const std::string syntax = h.syntax.empty() ? "pixel data" : h.syntax;
  const unsigned frames = img.GetNumberOfDimensions() > 2 ? img.GetDimension(2) : 1;
  if (img.GetDimension(0) != h.columns || img.GetDimension(1) != h.rows || frames != h.frames)
    badInput(h.path, "pixel data holds " + std::to_string(img.GetDimension(0)) + " x " +
                         std::to_string(img.GetDimension(1)) + " x " + std::to_string(frames) +
                         " samples, the header says " + std::to_string(h.columns) + " x " +
                         std::to_string(h.rows) + " x " + std::to_string(h.frames));
  const gdcm::PixelFormat& pf = img.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1)
    badInput(h.path, "decodes to " + std::to_string(pf.GetSamplesPerPixel()) +
                         " samples per pixel; an iso-surface needs one value per voxel");
  if (pf.GetBitsAllocated() % 8 != 0 || pf.GetBitsAllocated() == 0 || pf.GetBitsAllocated() > 32)
    badInput(h.path, "decoded samples of " + std::to_string(pf.GetBitsAllocated()) + " bits are not supported");
  const size_t slice = size_t(h.rows) * h.columns;
  const size_t need = slice * frames * (pf.GetBitsAllocated() / 8);
  if (img.GetBufferLength() != need)
    badInput(h.path, "pixel data decodes to " + std::to_string(img.GetBufferLength()) + " bytes, expected " +
                         std::to_string(need));
  std::vector<char> buf(need);
  if (!img.GetBuffer(buf.data()))
    badInput(h.path, "pixel data cannot be decoded (corrupt or truncated " + syntax + " data)");
  // GDCM swaps big-endian data in 16-bit words whatever the sample size, so
  // 32-bit samples come out with their halves exchanged.
  if (pf.GetBitsAllocated() == 32 && h.syntax == "1.2.840.10008.1.2.2")
    for (size_t i = 0; i + 4 <= buf.size(); i += 4) {
      std::swap(buf[i], buf[i + 2]);
      std::swap(buf[i + 1], buf[i + 3]);
    }
  const SampleDecoder sample(pf);
  for (const Frame& f : h.frameGeometry) {
    const size_t k = sliceOf.at({h.path, f.index});
    float* out = v.values.data() + k * slice;
    const size_t base = size_t(f.index) * slice;
    for (size_t i = 0; i < slice; ++i)
      out[i] = static_cast<float>(sample(buf.data(), base + i) * f.slope + f.intercept);
  }
}

void printNote(const std::string& path, const std::string& text) {
  std::fprintf(stderr, "%s: note: %s\n", path.c_str(), text.c_str());
}

}  // namespace

std::string describeSeries(const DicomSeries& s, size_t index) {
  std::string out = std::to_string(index) + ") " + s.uid + " " + (s.modality.empty() ? "?" : s.modality);
  if (!s.description.empty()) out += " \"" + s.description + "\"";
  out += ", " + std::to_string(s.files) + (s.files == 1 ? " file" : " files");
  if (s.dims[0] > 0)
    out += ", " + std::to_string(s.dims[0]) + " x " + std::to_string(s.dims[1]) + " x " + std::to_string(s.dims[2]);
  if (!s.volume) out += " (skipped: " + s.note + ")";
  return out;
}

std::string dicomListingText(const DicomListing& l, const std::string& series, bool& choiceNeeded) {
  std::string out = "DICOM series (" + std::to_string(l.series.size()) + "):\n";
  size_t volumes = 0;
  for (size_t i = 0; i < l.series.size(); ++i) {
    out += "  " + describeSeries(l.series[i], i + 1) + "\n";
    volumes += l.series[i].volume;
  }
  if (l.nonDicomFiles)
    out += "  (" + std::to_string(l.nonDicomFiles) + (l.nonDicomFiles == 1 ? " file that is" : " files that are") +
           " not DICOM)\n";
  choiceNeeded = series.empty() && volumes > 1;
  if (choiceNeeded)
    out += "several series are volumes: choose one with --series UID or --series N (in a scene: series = \"N\")\n";
  return out + "\n";
}

bool isDicomInput(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return true;
  std::string name = std::filesystem::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  const std::string ext = std::filesystem::path(name).extension().string();
  if (name == "dicomdir" || ext == ".dcm" || ext == ".dicom") return true;
  // A missing path without extension was most likely meant as a folder:
  // the DICOM loader says it does not exist rather than "unknown format".
  if (ext.empty() && !std::filesystem::exists(path, ec)) return true;
  std::ifstream in(path, std::ios::binary);
  char buf[132];
  return in.read(buf, 132) && std::memcmp(buf + 128, "DICM", 4) == 0;
}

namespace {

DicomListing listHere(const std::string& path) {
  const dicom::Scan scan = dicom::scanInput(path);
  DicomListing out;
  out.nonDicomFiles = scan.nonDicomFiles;
  for (const Series& s : scan.series) out.series.push_back(s.info);
  return out;
}

// Notes (skipped series and files) are returned, not printed: this runs in
// the reader's child, whose stderr is discarded.
VoxelData loadHere(const std::string& path, const LoadOptions& options, std::vector<std::string>& notes) {
  const std::string& wanted = options.series;
  auto note = [&](const std::string&, const std::string& text) { notes.push_back(text); };
  const dicom::Scan scan = dicom::scanInput(path);
  const size_t chosen = chooseSeries(path, scan, wanted);
  const Series& s = scan.series[chosen];
  if (!s.info.volume) badInput(path, "series " + s.info.uid + " cannot be loaded as a volume: " + s.info.note);
  if (scan.series.size() > 1 && wanted.empty()) {
    std::string skipped;
    for (size_t i = 0; i < scan.series.size(); ++i)
      if (i != chosen) skipped += (skipped.empty() ? "" : "; ") + describeSeries(scan.series[i].info, i + 1);
    note(path, "skipped " + skipped);
  }
  if (scan.nonDicomFiles > 0)
    note(path, "skipped " + std::to_string(scan.nonDicomFiles) +
                   (scan.nonDicomFiles == 1 ? " file that is" : " files that are") + " not DICOM");

  const Stack st = stackFrames(path, s);
  const FileHeader& first = s.files.front();
  VoxelData v;
  v.source = path;
  v.type = storedType(first);
  v.dims = {first.columns, first.rows, st.order.size()};
  checkDimensions(path, {v.dims[0], v.dims[1], v.dims[2]});
  v.spacing = Vec3(st.pixelSpacing[1], st.pixelSpacing[0], st.step);
  v.origin = st.order.front()->position;
  v.direction.setCol(0, st.row);
  v.direction.setCol(1, st.column);
  v.direction.setCol(2, st.normal);
  v.space = "LPS";

  std::map<std::pair<std::string, unsigned>, size_t> sliceOf;
  for (size_t k = 0; k < st.order.size(); ++k) sliceOf[{st.order[k]->file, st.order[k]->index}] = k;
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (const FileHeader& h : s.files) {
    if (storedType(h) != v.type)
      badInput(path, "mixed sample types in series " + s.info.uid + ": " + fileName(h.path) + " holds " +
                         scalarName(storedType(h)) + ", " + fileName(first.path) + " holds " + scalarName(v.type));
    for (const Frame& f : h.frameGeometry) {
      const std::array<double, 2> r = rescaledRange(h, f);
      lo = std::min(lo, r[0]);
      hi = std::max(hi, r[1]);
    }
  }
  v.formatRange = {lo, hi};
  allocateSamples(v.values, v.voxelCount(), v.source, options.limits);
  for (const FileHeader& h : s.files) decodeFile(h, sliceOf, v);
  return v;
}

namespace fs = std::filesystem;

// GDCM's reader runs in a child process (core/child_reader.h): Debian's GDCM
// keeps its assertions, and fuzzed headers trip them (and crash its JPEG 2000
// header parser, and allocate an element's stated length before reading it).
// The child may allocate 32 times the input's size, at least 256 MiB: it
// holds the float volume and its copy for the pipe, 8 bytes per voxel, which
// is 16 times 16-bit samples stored as they are and 32 times samples
// compressed 2:1; and a small corrupt file then fails in a fraction of a
// second instead of zero-filling the gigabyte GDCM was told to allocate.
uint64_t inputBytes(const std::string& path) {
  std::error_code ec;
  fs::path root = path;
  if (!fs::is_directory(root, ec) && root.filename() == "DICOMDIR") root = root.parent_path();
  if (!fs::is_directory(root, ec)) {
    const uintmax_t n = fs::file_size(root, ec);
    return ec ? 0 : n;
  }
  uint64_t total = 0;
  for (fs::recursive_directory_iterator it(root, ec), end; it != end && !ec; it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  return total;
}

std::string readDicom(const std::string& path, const ResourceLimits& limits,
                      const std::function<std::string()>& read) {
  const uint64_t bytes = inputBytes(path);
  const uint64_t budget = childReadBudget(bytes, 32, uint64_t(256) << 20, limits);
  return readInChild(path, "cannot read DICOM: GDCM's reader", budget, read, ChildDeadline::forInput(bytes));
}

nlohmann::json toJson(const DicomSeries& s) {
  return {{"uid", s.uid}, {"modality", s.modality}, {"description", s.description}, {"number", s.number},
          {"files", s.files}, {"dims", s.dims}, {"syntaxes", s.syntaxes}, {"volume", s.volume}, {"note", s.note}};
}

DicomSeries seriesFromJson(const nlohmann::json& j) {
  DicomSeries s;
  s.uid = j.at("uid");
  s.modality = j.at("modality");
  s.description = j.at("description");
  s.number = j.at("number");
  s.files = j.at("files");
  s.dims = j.at("dims");
  s.syntaxes = j.at("syntaxes").get<std::vector<std::string>>();
  s.volume = j.at("volume");
  s.note = j.at("note");
  return s;
}

}  // namespace

DicomListing listDicomSeries(const std::string& path, const ResourceLimits& limits) {
  const std::string reply = readDicom(path, limits, [&] {
    const DicomListing l = listHere(path);
    nlohmann::json j{{"non_dicom_files", l.nonDicomFiles}, {"series", nlohmann::json::array()}};
    for (const DicomSeries& s : l.series) j["series"].push_back(toJson(s));
    // Replace, not throw: a description in Latin-1 (ISO_IR 100) is no
    // UTF-8, and must not make the series unreadable.
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  });
  const nlohmann::json j = nlohmann::json::parse(reply);
  DicomListing l;
  l.nonDicomFiles = j.at("non_dicom_files");
  for (const nlohmann::json& s : j.at("series")) l.series.push_back(seriesFromJson(s));
  return l;
}

// The child sends a JSON header line (grid, type, range, notes) and then the
// samples as raw floats.
VoxelData loadDicom(const std::string& path, const LoadOptions& options) {
  const std::string reply = readDicom(path, options.limits, [&] {
    std::vector<std::string> notes;
    const VoxelData v = loadHere(path, options, notes);
    std::array<double, 9> direction{};
    for (int i = 0; i < 9; ++i) direction[size_t(i)] = v.direction[i / 3][i % 3];
    const nlohmann::json head{{"dims", v.dims},
                              {"spacing", {v.spacing[0], v.spacing[1], v.spacing[2]}},
                              {"origin", {v.origin[0], v.origin[1], v.origin[2]}},
                              {"direction", direction},
                              {"type", int(v.type)},
                              {"range", v.formatRange},
                              {"space", v.space},
                              {"notes", notes}};
    std::string out = head.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + '\n';
    out.append(reinterpret_cast<const char*>(v.values.data()), v.values.size() * sizeof(float));
    return out;
  });
  const size_t eol = reply.find('\n');
  if (eol == std::string::npos) internalError(path + ": DICOM reader's child sent no header");
  const nlohmann::json head = nlohmann::json::parse(reply.substr(0, eol));
  VoxelData v;
  v.source = path;
  v.dims = head.at("dims");
  for (int i = 0; i < 3; ++i) {
    v.spacing[i] = head.at("spacing")[size_t(i)];
    v.origin[i] = head.at("origin")[size_t(i)];
  }
  for (int i = 0; i < 9; ++i) v.direction[i / 3][i % 3] = head.at("direction")[size_t(i)];
  v.type = ScalarType(head.at("type").get<int>());
  v.formatRange = head.at("range");
  v.space = head.at("space");
  const size_t bytes = reply.size() - eol - 1;
  if (bytes != v.voxelCount() * sizeof(float)) internalError(path + ": DICOM reader's child sent a short volume");
  allocateSamples(v.values, v.voxelCount(), path, options.limits);
  std::memcpy(v.values.data(), reply.data() + eol + 1, bytes);
  for (const nlohmann::json& n : head.at("notes")) printNote(path, n.get<std::string>());
  return v;
}

}  // namespace vf
