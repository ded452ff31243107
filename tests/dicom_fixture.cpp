#include "dicom_fixture.h"

#include "volume/loaders/dicom_scan.h"

#include <gdcmAttribute.h>
#include <gdcmDataElement.h>
#include <gdcmImage.h>
#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageWriter.h>
#include <gdcmWriter.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

namespace vf::test {

namespace {

gdcm::TransferSyntax::TSType gdcmSyntax(DicomSyntax s) {
  switch (s) {
    case DicomSyntax::ImplicitLittle: return gdcm::TransferSyntax::ImplicitVRLittleEndian;
    case DicomSyntax::ExplicitLittle: return gdcm::TransferSyntax::ExplicitVRLittleEndian;
    case DicomSyntax::ExplicitBig: return gdcm::TransferSyntax::ExplicitVRBigEndian;
    case DicomSyntax::Deflated: return gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian;
    case DicomSyntax::Rle: return gdcm::TransferSyntax::RLELossless;
    case DicomSyntax::JpegLossless: return gdcm::TransferSyntax::JPEGLosslessProcess14_1;
    case DicomSyntax::JpegLs: return gdcm::TransferSyntax::JPEGLSLossless;
    case DicomSyntax::Jpeg2000: return gdcm::TransferSyntax::JPEG2000Lossless;
    case DicomSyntax::JpegBaseline: return gdcm::TransferSyntax::JPEGBaselineProcess1;
  }
  return gdcm::TransferSyntax::ExplicitVRLittleEndian;
}

void put(gdcm::DataSet& ds, uint16_t group, uint16_t element, gdcm::VR vr, std::string value) {
  // DICOM values have even length; UIDs pad with NUL, text with a space.
  if (value.size() % 2) value += vr == gdcm::VR::UI ? '\0' : ' ';
  gdcm::DataElement de(gdcm::Tag(group, element));
  de.SetVR(vr);
  de.SetByteValue(value.data(), static_cast<uint32_t>(value.size()));
  ds.Replace(de);
}

std::string hexName(std::mt19937_64& rng) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

}  // namespace

const char* syntaxName(DicomSyntax s) {
  switch (s) {
    case DicomSyntax::ImplicitLittle: return "ImplicitVRLittleEndian";
    case DicomSyntax::ExplicitLittle: return "ExplicitVRLittleEndian";
    case DicomSyntax::ExplicitBig: return "ExplicitVRBigEndian";
    case DicomSyntax::Deflated: return "DeflatedExplicitVRLittleEndian";
    case DicomSyntax::Rle: return "RLELossless";
    case DicomSyntax::JpegLossless: return "JPEGLosslessSV1";
    case DicomSyntax::JpegLs: return "JPEGLSLossless";
    case DicomSyntax::Jpeg2000: return "JPEG2000Lossless";
    case DicomSyntax::JpegBaseline: return "JPEGBaseline";
  }
  return "?";
}

std::vector<DicomSyntax> allDicomSyntaxes() {
  return {DicomSyntax::ImplicitLittle, DicomSyntax::ExplicitLittle, DicomSyntax::ExplicitBig,
          DicomSyntax::Deflated,       DicomSyntax::Rle,            DicomSyntax::JpegLossless,
          DicomSyntax::JpegLs,         DicomSyntax::Jpeg2000};
}

VoxelData slabOf(const VoxelData& v, size_t slices) {
  VoxelData s = v;
  s.dims[2] = std::min(slices, v.dims[2]);
  s.values.assign(v.values.begin(),
                  v.values.begin() + static_cast<std::ptrdiff_t>(v.dims[0] * v.dims[1] * s.dims[2]));
  return s;
}

std::vector<std::string> writeDicomSeries(const VoxelData& v, const DicomSeriesSpec& spec) {
  dicom::quietGdcm();  // GDCM warns on stderr about what the writer leaves out
  std::filesystem::create_directories(spec.dir);
  const size_t nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
  std::mt19937_64 rng(spec.seed);
  std::vector<std::string> paths(nz);
  for (size_t k = 0; k < nz; ++k) paths[k] = spec.dir + "/" + hexName(rng);
  // Reversed, then a Fisher-Yates shuffle of our own (std::shuffle's order
  // differs between standard libraries).
  std::vector<size_t> order(nz);
  for (size_t k = 0; k < nz; ++k) order[k] = nz - 1 - k;
  for (size_t i = nz; i > 1; --i) std::swap(order[i - 1], order[rng() % i]);

  const int64_t lo = spec.isSigned ? -(int64_t(1) << (spec.bitsStored - 1)) : 0;
  const int64_t hi = spec.isSigned ? (int64_t(1) << (spec.bitsStored - 1)) - 1
                                   : (int64_t(1) << spec.bitsStored) - 1;
  for (size_t k : order) {
    DicomSliceHeader h;
    h.position = v.origin + v.direction.col(2) * (v.spacing[2] * double(k));
    h.row = v.direction.col(0);
    h.column = v.direction.col(1);
    h.pixelSpacing = {v.spacing[1], v.spacing[0]};
    h.rows = static_cast<unsigned>(ny);
    h.columns = static_cast<unsigned>(nx);
    h.instanceNumber = static_cast<int>(nz - k);  // against the position order
    if (spec.edit) spec.edit(k, h);
    if (h.skip) continue;

    const unsigned samples = h.samples;
    const unsigned bits = samples == 3 ? 8 : spec.bitsAllocated;
    const size_t bytesPer = bits / 8;
    std::vector<char> pixels(size_t(h.rows) * h.columns * samples * bytesPer);
    for (unsigned y = 0; y < h.rows; ++y)
      for (unsigned x = 0; x < h.columns; ++x) {
        const size_t src = (std::min<size_t>(x, nx - 1)) + nx * (std::min<size_t>(y, ny - 1) + ny * k);
        const double stored = (double(v.values[src]) - spec.intercept) / spec.slope;
        const int64_t s = std::llround(stored);
        if (std::abs(double(s) - stored) > 1e-9 || s < lo || s > hi)
          throw std::runtime_error("fixture: value " + std::to_string(v.values[src]) +
                                   " is not representable in the requested encoding");
        for (unsigned c = 0; c < samples; ++c) {
          const size_t at = ((size_t(y) * h.columns + x) * samples + c) * bytesPer;
          if (bytesPer == 1) {
            pixels[at] = static_cast<char>(static_cast<uint8_t>(s));
          } else {
            const uint16_t u = static_cast<uint16_t>(s);  // two's complement for signed
            pixels[at] = static_cast<char>(u & 0xff);
            pixels[at + 1] = static_cast<char>(u >> 8);
          }
        }
      }

    gdcm::ImageWriter writer;
    gdcm::Image& img = writer.GetImage();
    // Three dimensions of which the last is 1: with two, GDCM writes only
    // the first two components of Image Position (Patient).
    img.SetNumberOfDimensions(3);
    img.SetDimension(0, h.columns);
    img.SetDimension(1, h.rows);
    img.SetDimension(2, 1);
    img.SetPixelFormat(gdcm::PixelFormat(static_cast<unsigned short>(samples),
                                         static_cast<unsigned short>(bits),
                                         static_cast<unsigned short>(samples == 3 ? 8 : spec.bitsStored),
                                         static_cast<unsigned short>((samples == 3 ? 8 : spec.bitsStored) - 1),
                                         spec.isSigned && samples == 1 ? 1 : 0));
    img.SetPhotometricInterpretation(samples == 3 ? gdcm::PhotometricInterpretation::RGB
                                                  : gdcm::PhotometricInterpretation::MONOCHROME2);
    if (samples == 3) img.SetPlanarConfiguration(0);
    // GDCM's spacing is x first; it writes Pixel Spacing in DICOM's row-first order.
    img.SetSpacing(0, h.pixelSpacing[1]);
    img.SetSpacing(1, h.pixelSpacing[0]);
    img.SetSpacing(2, 1.0);
    const double origin[3] = {h.position[0], h.position[1], h.position[2]};
    img.SetOrigin(origin);
    const double cosines[6] = {h.row[0], h.row[1], h.row[2], h.column[0], h.column[1], h.column[2]};
    img.SetDirectionCosines(cosines);
    img.SetSlope(spec.slope);
    img.SetIntercept(spec.intercept);
    gdcm::DataElement pixelData(gdcm::Tag(0x7fe0, 0x0010));
    pixelData.SetByteValue(pixels.data(), static_cast<uint32_t>(pixels.size()));
    img.SetDataElement(pixelData);
    img.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);

    const gdcm::TransferSyntax target(gdcmSyntax(spec.syntax));
    if (target.IsEncapsulated() || target == gdcm::TransferSyntax::ExplicitVRBigEndian ||
        target == gdcm::TransferSyntax::ImplicitVRLittleEndian) {
      gdcm::ImageChangeTransferSyntax change;
      change.SetTransferSyntax(target);
      change.SetInput(img);
      if (!change.Change())
        throw std::runtime_error(std::string("fixture: GDCM cannot encode ") + syntaxName(spec.syntax));
      writer.SetImage(change.GetOutput());
    } else if (target == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) {
      // Deflate wraps the whole data set, not the pixels: no codec involved.
      img.SetTransferSyntax(target);
    }

    gdcm::DataSet& ds = writer.GetFile().GetDataSet();
    const std::string sop = spec.seriesUid + "." + std::to_string(k + 1);
    put(ds, 0x0008, 0x0016, gdcm::VR::UI,
        spec.modality == "CT" ? "1.2.840.10008.5.1.4.1.1.2" : "1.2.840.10008.5.1.4.1.1.4");
    put(ds, 0x0008, 0x0018, gdcm::VR::UI, sop);
    put(ds, 0x0008, 0x0060, gdcm::VR::CS, spec.modality);
    put(ds, 0x0008, 0x103e, gdcm::VR::LO, spec.description);
    put(ds, 0x0010, 0x0010, gdcm::VR::PN, "Fixture^LIDC2");
    put(ds, 0x0020, 0x000d, gdcm::VR::UI, spec.studyUid);
    put(ds, 0x0020, 0x000e, gdcm::VR::UI, spec.seriesUid);
    put(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(spec.seriesNumber));
    put(ds, 0x0020, 0x0013, gdcm::VR::IS, std::to_string(h.instanceNumber));
    put(ds, 0x0018, 0x0050, gdcm::VR::DS, "2.5");  // deliberately not the spacing: the loader must ignore it
    writer.SetFileName(paths[k].c_str());
    if (!writer.Write()) throw std::runtime_error("fixture: GDCM could not write " + paths[k]);
  }
  return paths;
}

void writeDicomMultiFrame(const VoxelData& v, const std::string& path, bool isSigned) {
  dicom::quietGdcm();  // GDCM warns on stderr about what the writer leaves out
  const size_t n = v.voxelCount();
  std::vector<char> pixels(n * 2);
  for (size_t i = 0; i < n; ++i) {
    const uint16_t u = static_cast<uint16_t>(static_cast<int16_t>(std::lround(v.values[i])));
    pixels[2 * i] = static_cast<char>(u & 0xff);
    pixels[2 * i + 1] = static_cast<char>(u >> 8);
  }
  gdcm::ImageWriter writer;
  gdcm::Image& img = writer.GetImage();
  img.SetNumberOfDimensions(3);
  for (unsigned a = 0; a < 3; ++a) {
    img.SetDimension(a, static_cast<unsigned>(v.dims[a]));
    img.SetSpacing(a, v.spacing[a]);
  }
  img.SetPixelFormat(gdcm::PixelFormat(1, 16, 16, 15, isSigned ? 1 : 0));
  img.SetPhotometricInterpretation(gdcm::PhotometricInterpretation::MONOCHROME2);
  const double origin[3] = {v.origin[0], v.origin[1], v.origin[2]};
  img.SetOrigin(origin);
  const openvdb::math::Vec3d r = v.direction.col(0), c = v.direction.col(1);
  const double cosines[6] = {r[0], r[1], r[2], c[0], c[1], c[2]};
  img.SetDirectionCosines(cosines);
  gdcm::DataElement pixelData(gdcm::Tag(0x7fe0, 0x0010));
  pixelData.SetByteValue(pixels.data(), static_cast<uint32_t>(pixels.size()));
  img.SetDataElement(pixelData);
  img.SetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  put(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.2.1");  // Enhanced CT Image Storage
  put(ds, 0x0008, 0x0018, gdcm::VR::UI, "1.2.826.0.1.3680043.10.1011.3.1");
  put(ds, 0x0008, 0x0060, gdcm::VR::CS, "CT");
  put(ds, 0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.10.1011.0");
  put(ds, 0x0020, 0x000e, gdcm::VR::UI, "1.2.826.0.1.3680043.10.1011.3");
  put(ds, 0x0020, 0x0011, gdcm::VR::IS, "1");
  writer.SetFileName(path.c_str());
  if (!writer.Write()) throw std::runtime_error("fixture: GDCM could not write " + path);
}

void writeDicomReport(const std::string& path, const std::string& seriesUid, int seriesNumber) {
  dicom::quietGdcm();  // GDCM warns on stderr about what the writer leaves out
  gdcm::Writer writer;
  gdcm::DataSet& ds = writer.GetFile().GetDataSet();
  put(ds, 0x0008, 0x0016, gdcm::VR::UI, "1.2.840.10008.5.1.4.1.1.88.11");
  put(ds, 0x0008, 0x0018, gdcm::VR::UI, seriesUid + ".1");
  put(ds, 0x0008, 0x0060, gdcm::VR::CS, "SR");
  put(ds, 0x0008, 0x103e, gdcm::VR::LO, "report");
  put(ds, 0x0020, 0x000d, gdcm::VR::UI, "1.2.826.0.1.3680043.10.1011.0");
  put(ds, 0x0020, 0x000e, gdcm::VR::UI, seriesUid);
  put(ds, 0x0020, 0x0011, gdcm::VR::IS, std::to_string(seriesNumber));
  writer.GetFile().GetHeader().SetDataSetTransferSyntax(gdcm::TransferSyntax::ExplicitVRLittleEndian);
  writer.GetFile().GetHeader().FillFromDataSet(ds);
  writer.SetFileName(path.c_str());
  if (!writer.Write()) throw std::runtime_error("fixture: GDCM could not write " + path);
}

}  // namespace vf::test
