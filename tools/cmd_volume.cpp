// Volume subcommands: info (what is in a file and where its surfaces are),
// convert (any readable volume to OpenVDB) and phantom (the synthetic data).
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "core/error.h"
#include "core/progress.h"
#include "json.h"
#include "volume/histogram.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
#include "volume/vdb_writer.h"

namespace vf::cli {

namespace {

struct InfoArgs {
  std::string file, grid;
  bool json = false;
  int bins = 32;
};

void runInfo(const InfoArgs& a, const Common& common) {
  Progress progress(common.quiet || a.json);
  progress.begin("load " + a.file);
  VoxelData v = loadVoxelData(a.file, LoadOptions{a.grid});
  progress.end("done");
  float lo = v.values.empty() ? 0.f : v.values[0], hi = lo;
  for (float x : v.values) { lo = std::min(lo, x); hi = std::max(hi, x); }
  Histogram fine = histogramOf(v, 256);
  std::vector<double> iso = suggestIsoValues(fine);
  const double f0 = v.formatRange[0], fspan = v.formatRange[1] - v.formatRange[0];
  auto norm = [&](double raw) { return (raw - f0) / fspan; };
  if (a.json) {
    std::printf("{\n  \"file\": %s,\n  \"dims\": [%zu, %zu, %zu],\n  \"spacing\": %s,\n  \"origin\": %s,\n",
                jsonString(a.file).c_str(), v.dims[0], v.dims[1], v.dims[2],
                jsonArray(std::vector<double>{v.spacing[0], v.spacing[1], v.spacing[2]}).c_str(),
                jsonArray(std::vector<double>{v.origin[0], v.origin[1], v.origin[2]}).c_str());
    std::printf("  \"direction\": [%s, %s, %s],\n",
                jsonArray(std::vector<double>{v.direction[0][0], v.direction[1][0], v.direction[2][0]}).c_str(),
                jsonArray(std::vector<double>{v.direction[0][1], v.direction[1][1], v.direction[2][1]}).c_str(),
                jsonArray(std::vector<double>{v.direction[0][2], v.direction[1][2], v.direction[2][2]}).c_str());
    std::printf("  \"type\": %s,\n  \"range\": %s,\n  \"format_range\": %s,\n", jsonString(scalarName(v.type)).c_str(),
                jsonArray(std::vector<double>{lo, hi}).c_str(),
                jsonArray(std::vector<double>{v.formatRange[0], v.formatRange[1]}).c_str());
    std::printf("  \"suggested_iso\": [");
    for (size_t i = 0; i < iso.size(); ++i)
      std::printf("%s{\"raw\": %s, \"normalised\": %s, \"percent\": %s}", i ? ", " : "", jsonNumber(iso[i]).c_str(),
                  jsonNumber(norm(iso[i])).c_str(), jsonNumber(100 * norm(iso[i])).c_str());
    std::printf("],\n  \"histogram\": {\"lo\": %s, \"hi\": %s, \"counts\": %s}\n}\n", jsonNumber(lo).c_str(),
                jsonNumber(hi).c_str(), jsonArray(fine.counts).c_str());
    return;
  }
  std::printf("file:      %s\n", a.file.c_str());
  std::printf("dims:      %zu x %zu x %zu (%zu voxels)\n", v.dims[0], v.dims[1], v.dims[2], v.voxelCount());
  std::printf("spacing:   %g %g %g\n", v.spacing[0], v.spacing[1], v.spacing[2]);
  std::printf("origin:    %g %g %g\n", v.origin[0], v.origin[1], v.origin[2]);
  std::printf("type:      %s (normalised over %g..%g)\n", scalarName(v.type), v.formatRange[0], v.formatRange[1]);
  std::printf("range:     %g .. %g\n\n", lo, hi);
  std::printf("histogram (log counts):\n%s\n", renderHistogram(histogramOf(v, a.bins), 78, a.bins).c_str());
  std::printf("suggested iso-values:      raw   normalised        %%\n");
  for (double x : iso) std::printf("                   %10.4g   %10.4f  %7.2f%%\n", x, norm(x), 100 * norm(x));
}

}  // namespace

void addInfo(CLI::App& app, Common& common) {
  auto a = std::make_shared<InfoArgs>();
  auto* c = app.add_subcommand("info", "dimensions, spacing, type, range, histogram and suggested iso-values of a volume");
  c->add_option("FILE", a->file, "volume file (.vdb .nrrd .nhdr .mha .mhd .vti .nii .nii.gz .desc)")->required();
  c->add_option("--grid", a->grid, "grid name in a .vdb file");
  c->add_option("--bins", a->bins, "histogram rows")->check(CLI::Range(4, 256));
  c->add_flag("--json", a->json, "machine-readable output");
  c->callback([a, &common] { runInfo(*a, common); });
}

void addConvert(CLI::App& app, Common& common) {
  auto in = std::make_shared<std::string>(), out = std::make_shared<std::string>(), grid = std::make_shared<std::string>();
  auto* c = app.add_subcommand("convert", "write any readable volume as OpenVDB (raw values, transform and type kept)");
  c->add_option("IN", *in, "input volume")->required();
  c->add_option("OUT", *out, "output .vdb")->required();
  c->add_option("--grid", *grid, "grid name in a .vdb input");
  c->callback([in, out, grid, &common] {
    if (out->size() < 4 || out->substr(out->size() - 4) != ".vdb") badInput(*out, "output must end in .vdb");
    Progress progress(common.quiet);
    progress.begin("convert " + *in);
    VoxelData v = loadVoxelData(*in, LoadOptions{*grid});
    writeVdb(v, *out);
    progress.end("wrote " + *out);
  });
}

void addPhantom(CLI::App& app, Common& common) {
  struct Args { std::string shape = "head", out; int size = 128, threads = 0; uint64_t seed = 1; };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("phantom", "write a synthetic volume: CT-like head, or a shape of known curvature");
  c->add_option("--shape", a->shape, "head, sphere, cylinder or torus")->capture_default_str();
  c->add_option("--size", a->size, "voxels per side (16..1024)")->capture_default_str();
  c->add_option("--seed", a->seed, "noise seed")->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads (0 = all cores); the volume does not depend on it");
  c->add_option("-o,--output", a->out, "output .vdb")->required();
  c->callback([a, &common] {
    if (a->out.size() < 4 || a->out.substr(a->out.size() - 4) != ".vdb") badInput(a->out, "output must end in .vdb");
    Progress progress(common.quiet);
    progress.begin("phantom " + a->shape);
    VoxelData v = makePhantom(parsePhantomShape(a->shape), a->size, a->seed, a->threads);
    writeVdb(v, a->out);
    progress.end("wrote " + a->out);
  });
}

}  // namespace vf::cli
