// A drawing as a pen plotter's SVG (issue 22 §5; docs/plotter.md): what an
// AxiDraw and the like plot, where the time goes into pen-up travel.
//
// Only strokes, in millimetres: dots become pen taps (zero-length
// subpaths), strokes polylines clipped to the printable box; fills, clip
// paths and the background are left out, and annotation text is drawn in
// single-stroke Hershey glyphs (output/hershey_text.h) where the SVG puts
// it, or left out when the font is not installed. One Inkscape
// layer per pen, a pen being one swarm ("1 bone", "2 skin": the AxiDraw
// extension plots layers by their leading number) and a last one for the
// annotations' lines and text, each in the colour most of its marks have —
// tones a visualiser shades by colour become that one pen colour. Per pen the
// polylines that meet end to end are merged and the paths ordered for short
// pen-up travel (output/plot_order.h). The output is atomic and the same
// drawing gives the same bytes.
#pragma once
#include <cstddef>
#include <string>

#include "output/hershey_text.h"
#include "styles/drawing.h"

namespace vf {

struct PlotOptions {
  double mergeMm = 0.1;       // polylines whose ends are this close are joined
  double speedMmS = 25.0;     // pen-down speed, for the time estimate
  double penUpSpeedMmS = 0;   // 0 = same as speedMmS
  double liftSeconds = 0.15;  // per pen lift (up and down again), for the estimate
  // Improvement steps per path after the greedy order (0 = greedy only): a
  // count, not a time, so the file is the same on any machine.
  size_t improveWork = 250;
  // Where the Hershey font (futural.jhf) is read from, for the text.
  std::string hersheyDir = StrokeFont::kDefaultDir;
};

struct PlotStats {
  double penDownMm = 0, penUpMm = 0;
  double penUpNaiveMm = 0;  // the same clipped, unmerged paths in the drawing's paint order
  size_t pens = 0;          // layers with something to plot
  size_t paths = 0, lifts = 0, dots = 0, fillsDropped = 0;
  size_t textsDropped = 0;  // annotation text, when the Hershey font is missing
  size_t textsPlotted = 0;  // annotation text drawn in Hershey strokes
  size_t charsReplaced = 0; // of those, characters the font lacks, drawn as '?'
  double seconds = 0;       // estimated plot time
  double orderSeconds = 0;  // merging and ordering took (measured, for the benchmark)
};

// Throws BadInput naming `path` when it cannot be written; nothing is left
// behind then.
void writePlotterSvg(const Drawing& d, const std::string& path, const PlotOptions& o, PlotStats* stats = nullptr);

// One line: "plot: 3 pens, 12,345 paths (6,000 pen taps), pen down 12.3 m,
// pen up 4.5 m (drawing order: 20.1 m), 12,345 lifts, about 1 h 10 min at
// 25 mm/s".
std::string plotSummary(const PlotStats& s, const PlotOptions& o);

// The time a plot takes by these figures: pen-down and pen-up travel at
// their speeds plus the lifts.
double plotSeconds(double penDownMm, double penUpMm, size_t lifts, const PlotOptions& o);

}  // namespace vf
