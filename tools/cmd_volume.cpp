// Volume subcommands: info (what is in a file and where its surfaces are),
// convert (any readable volume to OpenVDB) and phantom (the synthetic data,
// also on an anisotropic, oblique scan grid).
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "core/progress.h"
#include "info_labels.h"
#include "json_output.h"
#include "volume/histogram.h"
#include "volume/loaders/dicom.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
#include "volume/scan_smoothing.h"
#include "output/vdb_writer.h"
#include "output/output_file.h"

namespace vf::cli {

namespace {

struct InfoArgs {
  std::string file, grid;
  std::string series;  // DICOM only
  bool json = false;
  bool allowOutsideData = false;
  bool listSeries = false;  // DICOM: the series only, nothing loaded
  int bins = 32;
  bool labels = false;      // list the values as a label map
  std::string labelsFile;   // colour table naming them
  int layer = -1;           // of a layered .seg.nrrd
};

// --list-series: what a script (the cohort workflow) needs to draw each
// series of a folder that holds several, without loading any.
void listSeries(const InfoArgs& a, const Common& common) {
  if (!isDicomInput(a.file)) badInput(a.file, "--list-series: not a DICOM folder or file");
  const DicomListing listing = listDicomSeries(a.file, common.session.limits());
  if (!a.json) {
    bool choiceNeeded = false;
    std::printf("%s", dicomListingText(listing, "", choiceNeeded).c_str());
    return;
  }
  nlohmann::ordered_json j;
  j["file"] = a.file;
  j["series"] = nlohmann::json::array();
  size_t index = 0;
  for (const DicomSeries& s : listing.series)
    j["series"].push_back({{"index", ++index}, {"uid", s.uid}, {"modality", s.modality}, {"description", s.description},
                           {"number", s.number}, {"files", s.files}, {"dims", {s.dims[0], s.dims[1], s.dims[2]}},
                           {"volume", s.volume}, {"note", s.note}});
  j["non_dicom_files"] = listing.nonDicomFiles;
  std::printf("%s\n", dumpText(j, 2).c_str());
}

void runInfo(const InfoArgs& a, const Common& common) {
  if (a.listSeries) {
    listSeries(a, common);
    return;
  }
  // A DICOM folder may hold several series: list them first, and stop there
  // when several are volumes and none is chosen.
  if (isDicomInput(a.file) && !a.json) {
    bool choiceNeeded = false;
    std::printf("%s", dicomListingText(listDicomSeries(a.file, common.session.limits()), a.series, choiceNeeded).c_str());
    if (choiceNeeded) return;
  }
  Session& session = common.session;
  Progress& progress = session.progress();
  progress.setQuiet(common.quiet || a.json);
  progress.begin("load " + a.file);
  LoadOptions options{a.grid};
  options.allowOutsideData = a.allowOutsideData;
  options.series = a.series;
  options.limits = session.limits();
  options.layer = a.layer;
  VoxelData v = loadVoxelData(a.file, options);
  const std::vector<LabelRow> labels = infoLabelRows(v, a.labels, a.labelsFile, a.layer, session.limits());
  progress.end("done");
  float lo = v.values.empty() ? 0.f : v.values[0], hi = lo;
  for (float x : v.values) { lo = std::min(lo, x); hi = std::max(hi, x); }
  Histogram fine = histogramOf(v, 256);
  // The names a scene can use instead of a number (iso = "suggested:N",
  // "otsu:K"): the same histogram a loaded Volume finds them on.
  const NamedIsoValues named = nameIsoValues(fine);
  const std::vector<IsoSuggestion>& iso = named.suggested;
  // Thick slices: a smooth_mm for the scene (volume/scan_smoothing.h).
  const SmoothingSuggestion smoothing = suggestScanSmoothing(v.spacing);
  const double f0 = v.formatRange[0], fspan = v.formatRange[1] - v.formatRange[0];
  auto norm = [&](double raw) { return (raw - f0) / fspan; };
  // origin and direction are in the file's own frame; pictures use LPS.
  const openvdb::math::Mat3d lps = spaceToLps(v.space) * v.direction;
  auto columns = [](const openvdb::math::Mat3d& m) {
    return nlohmann::json::array({{m[0][0], m[1][0], m[2][0]}, {m[0][1], m[1][1], m[2][1]}, {m[0][2], m[1][2], m[2][2]}});
  };
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.file;
    j["dims"] = {v.dims[0], v.dims[1], v.dims[2]};
    j["spacing"] = {v.spacing[0], v.spacing[1], v.spacing[2]};
    j["origin"] = {v.origin[0], v.origin[1], v.origin[2]};
    j["direction"] = columns(v.direction);
    j["space"] = v.space;
    j["direction_lps"] = columns(lps);
    j["type"] = scalarName(v.type);
    j["range"] = {lo, hi};
    j["format_range"] = {v.formatRange[0], v.formatRange[1]};
    j["suggested_iso"] = nlohmann::json::array();
    for (size_t k = 0; k < iso.size(); ++k) {
      const auto& s = iso[k];
      j["suggested_iso"].push_back({{"name", "suggested:" + std::to_string(k + 1)}, {"raw", s.value}, {"normalised", norm(s.value)},
                                    {"percent", 100 * norm(s.value)}, {"separates", s.separates}});
    }
    if (std::isfinite(named.padding)) j["padding"] = named.padding;
    if (named.outer)
      j["otsu_outer"] = {{"name", "otsu"}, {"raw", named.outer->value}, {"normalised", norm(named.outer->value)},
                         {"separates", named.outer->separates}};
    j["otsu"] = nlohmann::json::array();
    for (size_t k = 0; k < named.otsu.size(); ++k)
      j["otsu"].push_back({{"name", "otsu:" + std::to_string(k + 1)}, {"raw", named.otsu[k].value},
                           {"normalised", norm(named.otsu[k].value)}, {"separates", named.otsu[k].separates}});
    j["histogram"] = {{"lo", lo}, {"hi", hi}, {"counts", fine.counts}};
    // 0 = no smoothing suggested (isotropic enough, or a label map).
    j["anisotropy"] = smoothing.anisotropy;
    j["suggested_smooth_mm"] = labels.empty() ? smoothing.smoothMm : 0.0;
    if (!labels.empty()) j["labels"] = labelRowsJson(labels);
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("file:      %s\n", a.file.c_str());
  std::printf("dims:      %zu x %zu x %zu (%zu voxels)\n", v.dims[0], v.dims[1], v.dims[2], v.voxelCount());
  std::printf("spacing:   %g %g %g\n", v.spacing[0], v.spacing[1], v.spacing[2]);
  std::printf("frame:     %s (origin and direction below are in it; pictures use LPS: +x left, +y posterior, +z superior)\n",
              v.space.c_str());
  std::printf("origin:    %g %g %g\n", v.origin[0], v.origin[1], v.origin[2]);
  auto printColumns = [](const char* label, const openvdb::math::Mat3d& m) {
    std::printf("%s", label);
    // Rounding noise of a rotation (7e-16) would hide the axes.
    auto clean = [](double x) { return std::abs(x) < 1e-9 ? 0.0 : x; };
    for (int c = 0; c < 3; ++c)
      std::printf("%s[%g %g %g]", c ? " " : "", clean(m[0][c]), clean(m[1][c]), clean(m[2][c]));
    std::printf("\n");
  };
  printColumns("direction: ", v.direction);
  printColumns("LPS dir:   ", lps);
  std::printf("type:      %s (normalised over %g..%g)\n", scalarName(v.type), v.formatRange[0], v.formatRange[1]);
  std::printf("range:     %g .. %g\n\n", lo, hi);
  std::printf("histogram (log counts):\n%s\n", renderHistogram(histogramOf(v, a.bins), 78, a.bins).c_str());
  std::printf("suggested iso-values (a scene may name them, e.g. iso = \"suggested:1\"):\n");
  std::printf("  %-13s %10s %12s %8s   %s\n", "name", "raw", "normalised", "%", "separates");
  for (size_t k = 0; k < iso.size(); ++k) {
    const auto& s = iso[k];
    std::printf("  %-13s %10.4g %12.4f %7.2f%%   %s\n", ("suggested:" + std::to_string(k + 1)).c_str(), s.value,
                norm(s.value), 100 * norm(s.value), s.separates.c_str());
  }
  if (std::isfinite(named.padding))
    std::printf("padding: the voxels at %g (outside the scanner's field of view) are left out of the suggestions\n",
                named.padding);
  // Both exist or neither (a constant volume).
  if (named.outer) {
    std::printf("Otsu thresholds: otsu = %g (%s: the outer surface); of four classes:", named.outer->value,
                named.outer->separates.c_str());
    for (size_t k = 0; k < named.otsu.size(); ++k) std::printf("%s otsu:%zu = %g", k ? "," : "", k + 1, named.otsu[k].value);
    std::printf("\n");
  }
  if (labels.empty() && smoothing.smoothMm > 0)
    std::printf("\n%s\n", describeSmoothingSuggestion(smoothing, v.spacing).c_str());
  if (!labels.empty()) std::printf("%s", labelRowsText(labels).c_str());
}

}  // namespace

void addInfo(CLI::App& app, Common& common) {
  auto a = std::make_shared<InfoArgs>();
  auto* c = app.add_subcommand("info", "dimensions, spacing, type, range, histogram and suggested iso-values of a volume");
  c->add_option("FILE", a->file, "volume file (.vdb .nrrd .nhdr .mha .mhd .vti .nii .nii.gz .desc)")->required();
  c->add_option("--grid", a->grid, "grid name in a .vdb file");
  c->add_option("--series", a->series, "DICOM series: SeriesInstanceUID or 1-based index in the listing");
  c->add_option("--bins", a->bins, "histogram rows")->check(CLI::Range(4, 256));
  c->add_flag("--json", a->json, "machine-readable output");
  c->add_flag("--list-series", a->listSeries, "DICOM: list the series (with --json as JSON) and load none");
  c->add_flag("--labels", a->labels, "a label map: list each value's voxels, mL and bounding box (automatic for a .seg.nrrd)");
  c->add_option("--labels-file", a->labelsFile, "colour table naming the labels (3D Slicer .ctbl/.txt or ITK-SNAP label file)");
  c->add_option("--layer", a->layer, "label layer of a layered .seg.nrrd (0-based)")->check(CLI::Range(0, 1000000));
  c->add_flag("--allow-outside-data", a->allowOutsideData, "let the header name data files outside its own folder");
  addLimitOptions(c, common.session);
  c->callback([a, &common] { runInfo(*a, common); });
}

void addConvert(CLI::App& app, Common& common) {
  auto in = std::make_shared<std::string>(), out = std::make_shared<std::string>(), grid = std::make_shared<std::string>();
  auto* c = app.add_subcommand("convert", "write any readable volume as OpenVDB (raw values, transform and type kept)");
  c->add_option("IN", *in, "input volume")->required();
  c->add_option("OUT", *out, "output .vdb")->required();
  c->add_option("--grid", *grid, "grid name in a .vdb input");
  auto outside = std::make_shared<bool>(false);
  c->add_flag("--allow-outside-data", *outside, "let the header name data files outside its own folder");
  addLimitOptions(c, common.session);
  c->callback([in, out, grid, outside, &common] {
    if (out->size() < 4 || out->substr(out->size() - 4) != ".vdb") badInput(*out, "output must end in .vdb");
    refuseOverwritingInputs(*out, {*in});
    Session& session = common.session;
    Progress& progress = session.progress();
    progress.setQuiet(common.quiet);
    progress.begin("convert " + *in);
    LoadOptions options{*grid};
    options.allowOutsideData = *outside;
    options.limits = session.limits();
    VoxelData v = loadVoxelData(*in, options);
    writeVdb(v, *out);
    progress.end("wrote " + *out);
  });
}

// "4,4,5" (or "4x4x5", "4 4 5"; one number for all three axes) as spacings in mm.
openvdb::math::Vec3d parseSpacing(const std::string& text) {
  std::string t = text;
  for (char& ch : t)
    if (ch == ',' || ch == 'x' || ch == 'X') ch = ' ';
  std::istringstream in(t);
  std::vector<double> v;
  double x = 0;
  while (in >> x) v.push_back(x);
  if (!in.eof() || (v.size() != 1 && v.size() != 3))
    badInput("--spacing \"" + text + "\": give three spacings in mm, e.g. --spacing 4,4,5 (or one for all axes)");
  return v.size() == 1 ? openvdb::math::Vec3d(v[0]) : openvdb::math::Vec3d(v[0], v[1], v[2]);
}

void addPhantom(CLI::App& app, Common& common) {
  struct Args {
    std::string shape = "head", out, spacing;
    int size = 128, threads = 0;
    uint64_t seed = 1;
    double oblique = 0.0;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("phantom", "write a synthetic volume: CT-like head, or a shape of known curvature");
  c->add_option("--shape", a->shape, "head, sphere, cylinder, torus or box")->capture_default_str();
  c->add_option("--size", a->size, "voxels per side (16..1024)")->capture_default_str();
  c->add_option("--seed", a->seed, "noise seed")->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads (0 = all cores); the volume does not depend on it");
  c->add_option("--spacing", a->spacing,
                 "sample like a scan: voxel spacing in mm, e.g. 4,4,5 (head or sphere at their size in mm, each voxel "
                 "the mean over its box; docs/scan-smoothing.md)");
  c->add_option("--oblique", a->oblique,
                "with a scan grid: tilt its axes by DEG about left-right, then DEG/2 about superior (-90..90)");
  c->add_option("-o,--output", a->out, "output .vdb")->required();
  c->callback([a, c, &common] {
    if (a->out.size() < 4 || a->out.substr(a->out.size() - 4) != ".vdb") badInput(a->out, "output must end in .vdb");
    const bool scanGrid = c->count("--spacing") > 0 || c->count("--oblique") > 0;
    if (scanGrid && c->count("--size") > 0)
      badInput("--size sets a phantom's voxels per side; a scan grid (--spacing, --oblique) is sized by its spacing");
    Session& session = common.session;
    Progress& progress = session.progress();
    progress.setQuiet(common.quiet);
    progress.begin("phantom " + a->shape);
    VoxelData v;
    if (scanGrid) {
      ScanPhantomGrid g;
      if (!a->spacing.empty()) g.spacing = parseSpacing(a->spacing);
      g.obliqueDegrees = a->oblique;
      v = makeScanPhantom(parsePhantomShape(a->shape), g, a->seed, a->threads);
    } else {
      v = makePhantom(parsePhantomShape(a->shape), a->size, a->seed, a->threads);
    }
    writeVdb(v, a->out);
    progress.end("wrote " + a->out);
  });
}

}  // namespace vf::cli
