// Writes small valid DICOM files for the fuzz_dicom seed corpus through the
// test fixture (GDCM's writer): one 6x5 slice per transfer syntax and pixel
// encoding the loader reads, and a 6x5x4 multi-frame object. Usage:
// fuzz_dicom_seeds OUTDIR.
#include <cstdio>
#include <filesystem>
#include <string>

#include "tests/dicom_fixture.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path out = argv[1];
  fs::create_directories(out);
  vf::VoxelData v;
  v.dims = {6, 5, 4};
  v.spacing = {0.7, 0.8, 1.5};
  v.values.resize(v.voxelCount());
  for (size_t i = 0; i < v.values.size(); ++i) v.values[i] = float((i * 37) % 200);
  v.type = vf::ScalarType::UInt16;
  v.formatRange = {0.0, 65535.0};
  const vf::VoxelData slice = vf::test::slabOf(v, 1);
  const fs::path work = out / "work";
  int n = 0;
  auto keep = [&](const std::string& file, const std::string& name) {
    fs::rename(file, out / (name + ".dcm"));
    ++n;
  };
  // GDCM's JPEG 2000 encoder writes past its output buffer when the coded
  // stream is larger than the raw pixels (ASan found it here on a 6x5
  // slice), so that syntax gets a 32x32 slice.
  vf::VoxelData large;
  large.dims = {32, 32, 1};
  large.spacing = v.spacing;
  large.type = v.type;
  large.formatRange = v.formatRange;
  large.values.resize(large.voxelCount());
  for (size_t i = 0; i < large.values.size(); ++i) large.values[i] = float((i * 37) % 200);
  for (vf::test::DicomSyntax s : vf::test::allDicomSyntaxes()) {
    vf::test::DicomSeriesSpec spec;
    spec.dir = (work / std::to_string(n)).string();
    spec.syntax = s;
    const vf::VoxelData& image = s == vf::test::DicomSyntax::Jpeg2000 ? large : slice;
    keep(vf::test::writeDicomSeries(image, spec).at(0), std::string("slice-") + vf::test::syntaxName(s));
  }
  {  // signed, rescaled, 12 bits stored (what CT scanners write)
    vf::test::DicomSeriesSpec spec;
    spec.dir = (work / "signed").string();
    spec.bitsStored = 12;
    spec.isSigned = true;
    spec.slope = 1.0;
    spec.intercept = -1024.0;
    vf::VoxelData hu = slice;
    for (float& x : hu.values) x -= 1000.0f;
    keep(vf::test::writeDicomSeries(hu, spec).at(0), "slice-signed12-rescaled");
  }
  {  // 8-bit samples
    vf::test::DicomSeriesSpec spec;
    spec.dir = (work / "u8").string();
    spec.bitsAllocated = spec.bitsStored = 8;
    keep(vf::test::writeDicomSeries(slice, spec).at(0), "slice-uint8");
  }
  vf::test::writeDicomMultiFrame(v, (out / "multiframe.dcm").string(), false);
  ++n;
  fs::remove_all(work);
  std::printf("%d DICOM seeds in %s\n", n, out.c_str());
  return 0;
}
