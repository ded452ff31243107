// bench stipple: one view of a stipple drawing end to end, per Δx of the
// Table 6.1 sets on a 256³ scan — the visibility stage (`visibility_s`), the
// StippleScaled visualiser with composition into a Drawing (`stipple_s`, as
// the runner's visualise() does it) and writing the drawing as SVG, PDF and
// PNG (`write_*_s`), each the median of several runs, with the SVG's size.
// The page is the one a scene gets when [output] gives no size (150 mm
// square, PNG at 200 dpi); the view and particle sets are bench
// visibility's, the stipples the demo skull's. A command, not a test.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "bench_stipples.h"
#include "bench_support.h"
#include "output/compose.h"
#include "scene/scene.h"
#include "view/visibility.h"
#include "styles/visualiser.h"
#include "output/writer.h"

namespace vf::cli {

namespace {

struct Row {
  double dx = 0;
  size_t particles = 0, dots = 0;
  int buffer = 0;
  double visibility = 0, stipple = 0, svg = 0, pdf = 0, png = 0, svgMb = 0, svgBytesPerDot = 0, pdfBytesPerDot = 0, peak = 0;
};

// Writing `d` as SVG, PDF and PNG, each the median of the runs; the SVG's size.
void timeWriting(const ViewBenchOptions& a, const StippleBench& sb, const Drawing& d, Row& r) {
  std::vector<double> tSvg, tPdf, tPng;
  for (int run = 0; run < a.runs; ++run) {
    auto t0 = Clock::now();
    writeSvg(d, sb.svgFile);
    tSvg.push_back(secondsSince(t0));
    t0 = Clock::now();
    writeCairo(d, sb.pdfFile, true, sb.wo);
    tPdf.push_back(secondsSince(t0));
    t0 = Clock::now();
    writeCairo(d, sb.pngFile, false, sb.wo);
    tPng.push_back(secondsSince(t0));
  }
  const double svgBytes = double(std::filesystem::file_size(sb.svgFile));
  r.svg = median(tSvg);
  r.pdf = median(tPdf);
  r.png = median(tPng);
  r.svgMb = svgBytes / 1e6;
  r.svgBytesPerDot = r.dots ? svgBytes / double(r.dots) : 0.0;
  const double pdfBytes = double(std::filesystem::file_size(sb.pdfFile));
  r.pdfBytesPerDot = r.dots ? pdfBytes / double(r.dots) : 0.0;
}

Row measureRow(const ViewBenchOptions& a, double dx, BenchSetup& b, const StippleBench& sb) {
  Row r;
  r.dx = dx;
  const Swarm s = benchSet(a, dx, b);
  r.particles = s.size();
  std::vector<double> tVis, tStipple;
  ViewVisibility seen;
  for (int run = 0; run < a.runs; ++run) {
    const auto t0 = Clock::now();
    seen = seeStipples(s, a.resolution, b, sb);
    tVis.push_back(secondsSince(t0));
  }
  r.buffer = seen.width;
  Drawing d;
  for (int run = 0; run < a.runs; ++run) {
    const auto t0 = Clock::now();
    d = drawStipples(b.session, *sb.vis, s, sb.style, sb.view, b.vol, seen);
    tStipple.push_back(secondsSince(t0));
  }
  r.dots = d.dotCount();
  r.visibility = median(tVis);
  r.stipple = median(tStipple);
  timeWriting(a, sb, d, r);
  r.peak = peakMb();
  return r;
}

void printReport(const ViewBenchOptions& a, const BenchSetup& b, const StippleBench& sb, const std::vector<Row>& rows) {
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["resolution"] = a.resolution;
    j["page_mm"] = sb.output.widthMm;
    j["dpi"] = sb.page.dpi;
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", r.particles}, {"dots", r.dots}, {"visibility_s", r.visibility},
                  {"stipple_s", r.stipple}, {"write_svg_s", r.svg}, {"write_pdf_s", r.pdf},
                  {"write_png_s", r.png}, {"svg_mb", r.svgMb}, {"svg_bytes_per_dot", r.svgBytesPerDot},
                  {"pdf_bytes_per_dot", r.pdfBytesPerDot}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, one view (azimuth 180, elevation 20), %g mm page at %g dpi, StippleScaled "
                "(threshold 0.9), median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), sb.output.widthMm, sb.page.dpi, a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {9, "dots"}, {7, "buffer"}, {13, "visibility_s"}, {10, "stipple_s"},
       {12, "write_svg_s"}, {12, "write_pdf_s"}, {12, "write_png_s"}, {7, "svg_mb"}, {9, "B/dot"}, {9, "pdf_B/dot"}, {8, "peak_mb"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10zu %9zu %7d %13.3f %10.3f %12.3f %12.3f %12.3f %7.2f %9.1f %9.1f %8.0f\n", r.dx, r.particles,
                    r.dots, r.buffer, r.visibility, r.stipple, r.svg, r.pdf, r.png, r.svgMb, r.svgBytesPerDot,
                    r.pdfBytesPerDot, r.peak);
      },
      "(visibility_s: the whole visibility stage at that ID buffer side; stipple_s: StippleScaled's marks "
      "composed into the drawing; write_*_s: writing the drawing to a local temporary folder; B/dot, pdf_B/dot: "
      "the SVG's and the PDF's bytes per dot; "
      "peak_mb = peak resident memory so far)");
}

void runStippleBench(const ViewBenchOptions& a, const Common& common) {
  BenchSetup b(a, common);
  const StippleBench sb(b.vol);
  std::vector<Row> rows;
  for (double dx : a.dx) {
    b.progress.begin("dx " + std::to_string(dx));
    rows.push_back(measureRow(a, dx, b, sb));
    b.progress.end(std::to_string(rows.back().particles) + " flies, " + std::to_string(rows.back().dots) + " dots");
  }
  printReport(a, b, sb, rows);
}

}  // namespace

void addStippleBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<ViewBenchOptions>();
  auto* c = bench->add_subcommand("stipple", "one view drawn end to end per Δx: visibility, StippleScaled, SVG/PDF/PNG");
  addBenchOptions(c, *a, "drawing");
  c->add_option("--resolution", a->resolution, "ID buffer side in pixels (0 = automatic, as scenes do)")
      ->check(CLI::Validator(
          [](std::string& v) {
            int n = 0;
            return CLI::detail::lexical_cast(v, n) && (n == 0 || (n >= 16 && n <= 16384))
                       ? std::string()
                       : std::string("must be 0 (automatic) or 16..16384");
          },
          "0 or 16..16384"))
      ->capture_default_str();
  c->callback([a, &common] { runStippleBench(*a, common); });
}

}  // namespace vf::cli
