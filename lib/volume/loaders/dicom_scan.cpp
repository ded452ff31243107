#include "volume/loaders/dicom_scan.h"

#include <gdcmDataSet.h>
#include <gdcmReader.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmStringFilter.h>
#include <gdcmTrace.h>
#include <gdcmUIDs.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace vf::dicom {

namespace {

const gdcm::Tag kPixelData(0x7fe0, 0x0010);
const gdcm::Tag kDirectoryRecords(0x0004, 0x1220);
const char* kDicomdirClass = "1.2.840.10008.1.3.10";
const char* kRtDoseClass = "1.2.840.10008.5.1.4.1.1.481.2";

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Attribute access through GDCM's StringFilter, which knows each tag's VR
// and byte order, so binary US values and text DS values read alike.
class Attributes {
 public:
  explicit Attributes(const gdcm::File& f) : file_(f) { filter_.SetFile(f); }
  const gdcm::DataSet& top() const { return file_.GetDataSet(); }

  std::string text(const gdcm::DataSet& ds, uint16_t g, uint16_t e) const {
    const gdcm::Tag t(g, e);
    if (!ds.FindDataElement(t) || ds.GetDataElement(t).IsEmpty()) return "";
    return trim(filter_.ToString(ds.GetDataElement(t)));
  }
  std::string text(uint16_t g, uint16_t e) const { return text(top(), g, e); }

  // Backslash-separated numbers; empty when absent or not all numbers.
  std::vector<double> numbers(const gdcm::DataSet& ds, uint16_t g, uint16_t e) const {
    const std::string s = text(ds, g, e);
    std::vector<double> out;
    size_t pos = 0;
    while (!s.empty() && pos <= s.size()) {
      size_t end = s.find('\\', pos);
      if (end == std::string::npos) end = s.size();
      const std::string item = trim(s.substr(pos, end - pos));
      char* stop = nullptr;
      const double d = std::strtod(item.c_str(), &stop);
      if (item.empty() || *stop != '\0' || !std::isfinite(d)) return {};
      out.push_back(d);
      pos = end + 1;
    }
    return out;
  }
  std::vector<double> numbers(uint16_t g, uint16_t e) const { return numbers(top(), g, e); }

  unsigned integer(uint16_t g, uint16_t e, unsigned fallback) const {
    const std::vector<double> n = numbers(g, e);
    return n.size() == 1 && n[0] >= 0 ? static_cast<unsigned>(n[0]) : fallback;
  }

 private:
  const gdcm::File& file_;
  gdcm::StringFilter filter_;
};

// The first item of sequence `g,e` in ds, or null.
const gdcm::DataSet* firstItem(const gdcm::DataSet& ds, uint16_t g, uint16_t e) {
  const gdcm::Tag t(g, e);
  if (!ds.FindDataElement(t)) return nullptr;
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(t).GetValueAsSQ();
  if (!sq || sq->GetNumberOfItems() == 0) return nullptr;
  return &sq->GetItem(1).GetNestedDataSet();
}

void setOrientation(Frame& f, const std::vector<double>& iop) {
  if (iop.size() != 6) return;
  f.hasOrientation = true;
  f.row = Vec3(iop[0], iop[1], iop[2]);
  f.column = Vec3(iop[3], iop[4], iop[5]);
}
void setPosition(Frame& f, const std::vector<double>& ipp) {
  if (ipp.size() != 3) return;
  f.hasPosition = true;
  f.position = Vec3(ipp[0], ipp[1], ipp[2]);
}
void setSpacing(Frame& f, const std::vector<double>& ps) {
  if (ps.size() != 2) return;
  f.hasSpacing = true;
  f.pixelSpacing = {ps[0], ps[1]};
}
void setRescale(const Attributes& a, const gdcm::DataSet& ds, Frame& f) {
  const std::vector<double> slope = a.numbers(ds, 0x0028, 0x1053);
  const std::vector<double> intercept = a.numbers(ds, 0x0028, 0x1052);
  if (slope.size() == 1) f.slope = slope[0];
  if (intercept.size() == 1) f.intercept = intercept[0];
}

// Enhanced multi-frame objects keep each frame's geometry in functional
// groups: per-frame items first, then the shared item.
void framesFromFunctionalGroups(const Attributes& a, FileHeader& h, const Frame& base) {
  const gdcm::DataSet& top = a.top();
  const gdcm::DataSet* shared = firstItem(top, 0x5200, 0x9229);
  gdcm::SmartPointer<gdcm::SequenceOfItems> perFrame =
      top.GetDataElement(gdcm::Tag(0x5200, 0x9230)).GetValueAsSQ();
  if (!perFrame || perFrame->GetNumberOfItems() != h.frames) {
    h.geometryProblem = "Per-frame Functional Groups hold " +
                        std::to_string(perFrame ? perFrame->GetNumberOfItems() : 0) +
                        " items for " + std::to_string(h.frames) + " frames";
    return;
  }
  for (unsigned i = 0; i < h.frames; ++i) {
    Frame f = base;
    f.index = i;
    const gdcm::DataSet& own = perFrame->GetItem(i + 1).GetNestedDataSet();
    for (const gdcm::DataSet* group : {shared, &own}) {  // per-frame values override shared ones
      if (!group) continue;
      if (const gdcm::DataSet* s = firstItem(*group, 0x0020, 0x9113)) setPosition(f, a.numbers(*s, 0x0020, 0x0032));
      if (const gdcm::DataSet* s = firstItem(*group, 0x0020, 0x9116)) setOrientation(f, a.numbers(*s, 0x0020, 0x0037));
      if (const gdcm::DataSet* s = firstItem(*group, 0x0028, 0x9110)) setSpacing(f, a.numbers(*s, 0x0028, 0x0030));
      if (const gdcm::DataSet* s = firstItem(*group, 0x0028, 0x9145)) setRescale(a, *s, f);
    }
    h.frameGeometry.push_back(f);
  }
}

// RT Dose grids give frame positions as offsets along the normal (Grid
// Frame Offset Vector): relative to the image position when the first offset
// is 0, otherwise absolute z, which the standard allows only for axial grids.
void framesFromGridOffsets(const std::vector<double>& offsets, FileHeader& h, const Frame& base) {
  if (offsets.size() != h.frames) {
    h.geometryProblem = "Grid Frame Offset Vector holds " + std::to_string(offsets.size()) +
                        " offsets for " + std::to_string(h.frames) + " frames";
    return;
  }
  if (!base.hasPosition || !base.hasOrientation) {
    h.geometryProblem = "multi-frame dose grid without Image Position/Orientation (Patient)";
    return;
  }
  const Vec3 normal = base.row.cross(base.column);
  const bool relative = offsets[0] == 0.0;
  if (!relative && (std::abs(normal[2] - 1.0) > 1e-6))
    h.geometryProblem = "absolute Grid Frame Offset Vector on a grid that is not axial";
  for (unsigned i = 0; i < h.frames; ++i) {
    Frame f = base;
    f.index = i;
    f.position = base.position + normal * (relative ? offsets[i] : offsets[i] - base.position[2]);
    h.frameGeometry.push_back(f);
  }
}

// The meta group's values (always explicit VR little endian) that matter
// before GDCM parses a file. False without the DICM magic.
struct Meta {
  std::string mediaClass, syntax;
};
bool readMeta(const std::vector<unsigned char>& b, Meta& meta) {
  if (b.size() < 132 || std::string(b.begin() + 128, b.begin() + 132) != "DICM") return false;
  for (size_t p = 132; p + 8 <= b.size() && b[p] == 0x02 && b[p + 1] == 0x00;) {
    const unsigned element = b[p + 2] | b[p + 3] << 8;
    const std::string vr(b.begin() + static_cast<std::ptrdiff_t>(p + 4), b.begin() + static_cast<std::ptrdiff_t>(p + 6));
    const bool longForm = vr == "OB" || vr == "OW" || vr == "OF" || vr == "SQ" || vr == "UT" || vr == "UN";
    if (longForm && p + 12 > b.size()) break;
    const size_t length = longForm ? size_t(b[p + 8] | b[p + 9] << 8 | b[p + 10] << 16 | size_t(b[p + 11]) << 24)
                                   : size_t(b[p + 6] | b[p + 7] << 8);
    const size_t value = p + (longForm ? 12 : 8);
    if (value + length > b.size()) break;
    const std::string text = trim(std::string(b.begin() + static_cast<std::ptrdiff_t>(value),
                                              b.begin() + static_cast<std::ptrdiff_t>(value + length)));
    if (element == 0x0002) meta.mediaClass = text;
    if (element == 0x0010) meta.syntax = text;
    p = value + length;
  }
  return true;
}

// The first `limit` bytes of a file (all of it when limit is 0).
std::vector<unsigned char> readBytes(const std::string& path, size_t limit) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) return {};
  if (limit == 0 || limit > size) limit = static_cast<size_t>(size);
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> b(limit);
  in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(limit));
  b.resize(static_cast<size_t>(in.gcount()));
  return b;
}

// What a folder walk may hand to GDCM: a Part 10 file (DICM magic), or a
// bare data set that starts with a group 0008 element (old files without
// preamble). Anything else is not offered to GDCM's guessing, which on
// random bytes is slow and on some malformed files aborts (PaddedFile).
bool looksLikeDicom(const std::string& path, Meta& meta) {
  const std::vector<unsigned char> b = readBytes(path, 8192);
  if (readMeta(b, meta)) return true;
  return b.size() >= 8 && ((b[0] == 0x08 && b[1] == 0x00) || (b[0] == 0x00 && b[1] == 0x08));
}

// A file's bytes followed by padding, for GDCM to parse. Debian's GDCM
// keeps its assertions, and on some malformed files (pydicom's
// DICOMDIR-nooffset) a first parse that runs into the end of the stream
// leaves it failed, and the retry in another encoding asserts on it: the
// process aborts. With padding the first attempt stops before the end and
// the retry fails cleanly. The padding must parse in the file's encoding:
// zeros (an empty (0000,0000) element) for little endian, a Data Set
// Trailing Padding element for big endian, where GDCM rejects zeros.
struct PaddedFile {
  std::istringstream in;
  explicit PaddedFile(const std::string& path) {
    std::vector<unsigned char> b = readBytes(path, 0);
    Meta meta;
    readMeta(b, meta);
    static const unsigned char bigEndianPadding[12] = {0xff, 0xfc, 0xff, 0xfc, 'O', 'B', 0, 0, 0, 0, 0, 0};
    const bool bareBigEndian = meta.syntax.empty() && b.size() >= 2 && b[0] == 0x00 && b[1] == 0x08;
    if (meta.syntax == "1.2.840.10008.1.2.2" || bareBigEndian)
      b.insert(b.end(), bigEndianPadding, bigEndianPadding + 12);
    else
      b.insert(b.end(), 16, 0);
    in.str(std::string(b.begin(), b.end()));
  }
};

// Reads everything but the pixels. False when GDCM cannot parse the file
// as DICOM at all.
bool readHeader(const std::string& path, FileHeader& h, bool& isDicomdir) {
  PaddedFile padded(path);
  gdcm::Reader reader;
  reader.SetStream(padded.in);
  if (!reader.ReadUpToTag(kPixelData)) return false;
  const gdcm::File& file = reader.GetFile();
  const Attributes a(file);
  const gdcm::FileMetaInformation& meta = file.GetHeader();
  std::string mediaClass;
  if (meta.FindDataElement(gdcm::Tag(0x0002, 0x0002))) {
    const gdcm::ByteValue* bv = meta.GetDataElement(gdcm::Tag(0x0002, 0x0002)).GetByteValue();
    if (bv) mediaClass = trim(std::string(bv->GetPointer(), bv->GetLength()));
  }
  isDicomdir = mediaClass == kDicomdirClass || file.GetDataSet().FindDataElement(kDirectoryRecords);
  if (isDicomdir) return true;
  h.path = path;
  h.sopClass = a.text(0x0008, 0x0016);
  if (h.sopClass.empty()) h.sopClass = mediaClass;
  h.modality = a.text(0x0008, 0x0060);
  h.seriesUid = a.text(0x0020, 0x000e);
  h.description = a.text(0x0008, 0x103e);
  h.seriesNumber = static_cast<int>(a.integer(0x0020, 0x0011, 0));
  const gdcm::TransferSyntax& ts = meta.GetDataSetTransferSyntax();
  h.syntax = ts.GetString() ? ts.GetString() : "";
  h.encapsulated = ts.IsEncapsulated() || ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian;

  h.photometric = a.text(0x0028, 0x0004);
  h.rows = a.integer(0x0028, 0x0010, 0);
  h.columns = a.integer(0x0028, 0x0011, 0);
  h.samples = a.integer(0x0028, 0x0002, 1);
  h.frames = std::max(1u, a.integer(0x0028, 0x0008, 1));
  h.bitsAllocated = a.integer(0x0028, 0x0100, 0);
  h.bitsStored = a.integer(0x0028, 0x0101, h.bitsAllocated);
  h.pixelRepresentation = a.integer(0x0028, 0x0103, 0);
  h.image = h.rows > 0 && h.columns > 0 && h.bitsAllocated > 0;
  if (!h.image) return true;

  Frame base;
  base.file = path;
  setPosition(base, a.numbers(0x0020, 0x0032));
  setOrientation(base, a.numbers(0x0020, 0x0037));
  setSpacing(base, a.numbers(0x0028, 0x0030));
  setRescale(a, a.top(), base);
  if (h.sopClass == kRtDoseClass) {
    const std::vector<double> scaling = a.numbers(0x3004, 0x000e);
    if (scaling.size() == 1) base.slope *= scaling[0];
  }
  if (file.GetDataSet().FindDataElement(gdcm::Tag(0x0028, 0x0009)) &&
      !file.GetDataSet().FindDataElement(gdcm::Tag(0x0028, 0x0008))) {
    // GDCM's image reader asserts (aborts) on this malformed header, so the
    // file must never reach it (pydicom's rtdose_1frame.dcm).
    h.geometryProblem = "Frame Increment Pointer without Number of Frames (malformed multi-frame header)";
  } else if (h.frames == 1 && !file.GetDataSet().FindDataElement(gdcm::Tag(0x5200, 0x9230))) {
    h.frameGeometry.push_back(base);
  } else if (file.GetDataSet().FindDataElement(gdcm::Tag(0x5200, 0x9230))) {
    framesFromFunctionalGroups(a, h, base);
  } else if (file.GetDataSet().FindDataElement(gdcm::Tag(0x3004, 0x000c))) {
    framesFromGridOffsets(a.numbers(0x3004, 0x000c), h, base);
  } else {
    h.geometryProblem = "multi-frame file without per-frame positions (no functional groups or "
                        "Grid Frame Offset Vector)";
  }
  for (const Frame& f : h.frameGeometry)
    if (h.geometryProblem.empty() && (!f.hasPosition || !f.hasOrientation || !f.hasSpacing))
      h.geometryProblem = std::string("no ") +
                          (!f.hasPosition ? "Image Position (Patient)"
                                          : !f.hasOrientation ? "Image Orientation (Patient)" : "Pixel Spacing") +
                          ", so its images are not placed in space";
  return true;
}

// Files a DICOMDIR references, resolved against its folder.
std::vector<std::string> dicomdirFiles(const std::string& path) {
  PaddedFile padded(path);
  gdcm::Reader reader;
  reader.SetStream(padded.in);
  if (!reader.Read()) badInput(path, "is not a readable DICOMDIR (GDCM cannot parse it)");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  if (!ds.FindDataElement(kDirectoryRecords)) badInput(path, "DICOMDIR has no Directory Record Sequence");
  gdcm::SmartPointer<gdcm::SequenceOfItems> sq = ds.GetDataElement(kDirectoryRecords).GetValueAsSQ();
  const Attributes a(reader.GetFile());
  const fs::path dir = fs::path(path).parent_path();
  std::vector<std::string> out;
  for (size_t i = 1; sq && i <= sq->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = sq->GetItem(i).GetNestedDataSet();
    std::string id = a.text(item, 0x0004, 0x1500);
    if (id.empty()) continue;  // patient, study and series records name no file
    std::replace(id.begin(), id.end(), '\\', '/');
    const fs::path file = dir / id;
    if (!fs::is_regular_file(file))
      badInput(path, "directory record " + std::to_string(i) + " references " + id +
                         ", which does not exist");
    out.push_back(file.string());
  }
  if (out.empty()) badInput(path, "DICOMDIR references no files");
  return out;
}

std::string syntaxLabel(const std::string& uid) {
  static const std::map<std::string, std::string> names = {
      {"1.2.840.10008.1.2", "implicit VR little endian"},
      {"1.2.840.10008.1.2.1", "explicit VR little endian"},
      {"1.2.840.10008.1.2.2", "explicit VR big endian"},
      {"1.2.840.10008.1.2.1.99", "deflated explicit VR little endian"},
      {"1.2.840.10008.1.2.5", "RLE lossless"},
      {"1.2.840.10008.1.2.4.50", "JPEG baseline"},
      {"1.2.840.10008.1.2.4.51", "JPEG extended"},
      {"1.2.840.10008.1.2.4.57", "JPEG lossless"},
      {"1.2.840.10008.1.2.4.70", "JPEG lossless SV1"},
      {"1.2.840.10008.1.2.4.80", "JPEG-LS lossless"},
      {"1.2.840.10008.1.2.4.81", "JPEG-LS near-lossless"},
      {"1.2.840.10008.1.2.4.90", "JPEG 2000 lossless"},
      {"1.2.840.10008.1.2.4.91", "JPEG 2000"}};
  auto it = names.find(uid);
  return it == names.end() ? uid : it->second;
}

std::string sopName(const std::string& uid) {
  gdcm::UIDs u;
  if (!uid.empty() && u.SetFromUID(uid.c_str()) && u.GetName()) return u.GetName();
  return uid.empty() ? "no SOP Class" : uid;
}

// Whether a series can be stacked, and if not, why (the loader's first
// refusals; the geometry checks come when it is stacked).
void classify(Series& s) {
  DicomSeries& info = s.info;
  info.volume = false;
  for (const FileHeader& h : s.files) {
    if (!h.image) {
      info.note = "not an image (" + sopName(h.sopClass) + ")";
      return;
    }
  }
  for (const FileHeader& h : s.files) {
    if (h.samples != 1) {
      info.note = "colour images (" + std::to_string(h.samples) + " samples per pixel, " + h.photometric +
                  "): an iso-surface needs one value per voxel";
      return;
    }
    if (h.photometric != "MONOCHROME1" && h.photometric != "MONOCHROME2" && !h.photometric.empty()) {
      info.note = "Photometric Interpretation " + h.photometric + " is not a grey-scale image";
      return;
    }
    if (!h.geometryProblem.empty()) {
      info.note = h.geometryProblem + " (" + sopName(h.sopClass) + ")";
      return;
    }
  }
  info.volume = true;
}

}  // namespace

void quietGdcm() {
  gdcm::Trace::SetWarning(false);
  gdcm::Trace::SetDebug(false);
  gdcm::Trace::SetError(false);
}

namespace {

// The files an input stands for: a folder's regular files (sorted, so the
// scan does not depend on the directory order), a DICOMDIR's references, or
// the file itself.
std::vector<std::string> inputFiles(const std::string& path, bool& fromFolder) {
  std::error_code ec;
  std::vector<std::string> files;
  fromFolder = false;
  if (fs::is_directory(path, ec)) {
    fromFolder = true;
    for (fs::recursive_directory_iterator it(path, ec), end; it != end && !ec; it.increment(ec))
      if (it->is_regular_file(ec)) files.push_back(it->path().string());
    if (ec) badInput(path, "cannot list the folder: " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) badInput(path, "folder holds no files");
  } else if (!fs::exists(path, ec)) {
    badInput(path, "does not exist");
  } else if (lower(fs::path(path).filename().string()) == "dicomdir") {
    files = dicomdirFiles(path);
  } else {
    files.push_back(path);
  }
  return files;
}

// Reads the headers of `files` into series by SeriesInstanceUID. In a folder,
// files that are not DICOM are counted and skipped; a file given on its own
// must be DICOM. `files` may grow: a DICOMDIR given under another name
// stands for the files it references.
std::map<std::string, Series> readSeriesHeaders(std::vector<std::string>& files, bool fromFolder, Scan& scan) {
  std::map<std::string, Series> byUid;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string f = files[i];
    FileHeader h;
    bool isDicomdir = false;
    if (fromFolder) {
      Meta meta;
      if (!looksLikeDicom(f, meta)) {
        ++scan.nonDicomFiles;
        continue;
      }
      // A folder's DICOMDIR only indexes files the walk finds anyway.
      if (meta.mediaClass == kDicomdirClass) continue;
    }
    if (!readHeader(f, h, isDicomdir)) {
      if (!fromFolder) badInput(f, "is not a DICOM file (GDCM cannot parse its header)");
      ++scan.nonDicomFiles;
      continue;
    }
    if (isDicomdir) {
      if (!fromFolder && i == 0) {
        const std::vector<std::string> referenced = dicomdirFiles(f);
        files.insert(files.end(), referenced.begin(), referenced.end());
      }
      continue;
    }
    byUid[h.seriesUid].files.push_back(std::move(h));
  }
  return byUid;
}

// What the listing says about a series, from its first file and its count
// of frames and transfer syntaxes.
void describe(const std::string& uid, Series& s) {
  const FileHeader& h = s.files.front();
  s.info.uid = uid.empty() ? "(no SeriesInstanceUID)" : uid;
  s.info.modality = h.modality;
  s.info.description = h.description;
  s.info.number = h.seriesNumber;
  s.info.files = s.files.size();
  s.info.dims = {h.columns, h.rows, 0};
  std::set<std::string> syntaxes;
  for (const FileHeader& f : s.files) {
    s.info.dims[2] += f.image ? f.frames : 0;
    syntaxes.insert(syntaxLabel(f.syntax));
  }
  s.info.syntaxes.assign(syntaxes.begin(), syntaxes.end());
  classify(s);
}

}  // namespace

Scan scanInput(const std::string& path) {
  quietGdcm();
  Scan scan;
  scan.input = path;
  bool fromFolder = false;
  std::vector<std::string> files = inputFiles(path, fromFolder);
  std::map<std::string, Series> byUid = readSeriesHeaders(files, fromFolder, scan);
  if (byUid.empty())
    badInput(path, fromFolder ? "folder holds no DICOM files (" + std::to_string(scan.nonDicomFiles) +
                                    " other files)"
                              : "holds no DICOM object");
  for (auto& [uid, s] : byUid) {
    describe(uid, s);
    scan.series.push_back(std::move(s));
  }
  // Series number first (the order a radiology viewer shows), UID to break ties.
  std::stable_sort(scan.series.begin(), scan.series.end(), [](const Series& a, const Series& b) {
    return a.info.number != b.info.number ? a.info.number < b.info.number : a.info.uid < b.info.uid;
  });
  return scan;
}

}  // namespace vf::dicom
