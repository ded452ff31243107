// What bench stipple and bench view share: one view of a bench set drawn in
// the demo skull's stipples, composed as a scene's swarms are, and written
// into a scratch folder.
#pragma once
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "bench_support.h"
#include "output/compose.h"
#include "output/writer.h"
#include "scene/scene.h"
#include "styles/visualiser.h"
#include "view/visibility.h"

namespace vf::cli {

// A fresh folder for the written files, removed with everything in it.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "volumeflies-bench-XXXXXX").string();
    if (!mkdtemp(pattern.data())) badInput("bench: cannot create a temporary folder under " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// One swarm's marks in this view, composed as runner.cpp's visualise() does.
inline Drawing drawStipples(Session& session, const Visualiser& vis, const Swarm& s, const SwarmStyle& style, const View& view,
                     const Volume& vol, const ViewVisibility& seen) {
  std::vector<SwarmMarks> marks(1);
  SwarmInView in{session, s, style, view, vol, &seen.labels[0], seen.cones[0]};
  in.spacing = !seen.spacings.empty() && seen.spacings[0] > 0 ? seen.spacings[0] : particleSpacing(s);
  marks[0].name = style.name;
  marks[0].order = style.drawOrder;
  marks[0].depthTest = style.depthTest;
  vis.draw(in, marks[0].marks);
  Composition c;
  c.width = view.page.width;
  c.height = view.page.height;
  c.clip = view.page.printable();
  c.background = view.page.background;
  return compose(marks, c);
}

// What every Δx draws with: the page a scene gets when [output] gives no
// size (150 mm square, PNG at 200 dpi), its view, the demo skull's stipples
// (lib/scene/default_scene.cpp) and where the files go.
struct StippleBench {
  OutputSpec output;
  Page page = output.page();
  View view;
  SwarmStyle style;
  std::unique_ptr<Visualiser> vis;
  WriteOptions wo;
  ScratchDir scratch;
  std::string svgFile = scratch.file("bench.svg"), pdfFile = scratch.file("bench.pdf"),
              pngFile = scratch.file("bench.png");

  explicit StippleBench(const Volume& vol) : view(benchView(page, vol)) {
    style.name = "stipples";
    Colour::parse("#1a1a1a", style.colour);
    toml::table visTable{{"max_size", "1 spacing"}, {"power", 0.5}, {"threshold", 0.9}};
    Params visParams(&visTable, "bench", "StippleScaled");
    vis = makeVisualiser("StippleScaled", visParams);
    vis->prepare(vol);
    wo.pngDpi = page.dpi;
  }
};


// bench stipple's and bench view's options: the bench set's, and the ID
// buffer side (0: what the page gets).
struct ViewBenchOptions : BenchOptions {
  int resolution = 0;
  // bench view: degrees of azimuth between one run's view and the next (a
  // drag or a turntable), so no later view repeats an earlier one.
  double orbit = 3.0;
};

// The visibility stage for the bench set alone, filtering, at `resolution`
// (0: what the page gets).
inline ViewVisibility seeStipples(const Swarm& s, int resolution, BenchSetup& b, const View& view) {
  BufferSettings buffer;
  buffer.resolution = resolution;
  FilterSettings filter;
  filter.enabled = true;
  return computeVisibility({&s}, {filter}, view, buffer, b.ctx.threads, {&b.vol, &b.session});
}
inline ViewVisibility seeStipples(const Swarm& s, int resolution, BenchSetup& b, const StippleBench& sb) {
  return seeStipples(s, resolution, b, sb.view);
}

}  // namespace vf::cli
