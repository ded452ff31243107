#include "styles/contour_base.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/parallel.h"
#include "styles/hatch_strokes.h"
#include "surface/curvature.h"
#include "styles/even_spacing.h"
#include "styles/stroke_chains.h"
#include "styles/suggestive_contours.h"
#include "styles/traced_contours.h"
#include "volume/volume.h"

namespace vf {

ContourBase::ContourBase(Params& p, const BuildContext& c, HatchSettings::Direction direction)
    : direction_(direction) {
  threshold_ = p.getDouble("threshold", 0.4, "flies with n.e below this are contour flies (Table 6.2: 0.4); with constant_width, tau below this many particle spacings");
  settings_.segments = int(p.getInt("segments", 10, 1, 1000, "segments per contour piece (Table 6.2: 10)"));
  settings_.length = p.getDouble("length", 0.005, "segment length in window units (Table 6.2: 0.005)");
  width_ = MarkSize::read(p, "width", "0.5 pt", "line width: points, \"N mm\", \"N pt\" or \"N spacing\"");
  settings_.reproject = p.getBool("reproject", true, "pull every traced point back onto the iso-surface");
  chain_ = p.getBool("chain", true, "draw the pieces as long strokes: a piece keeps only what no nearer-to-the-silhouette piece covers (half a particle spacing, or 'spacing'), and pieces meeting end to end join (styles/stroke_chains.h)");
  snap_ = p.getBool("snap", true, "SilhouetteFollow with chain: start each piece on the silhouette itself (n.e = 0), reached along the surface, so one silhouette is one line, not a band of parallel ones; false = the pieces start at their flies (the thesis)");
  cuts_ = p.getBool("cuts", true, "SilhouetteFollow with snap: where a face of the data box cuts the surface (a scan ending inside the body) and looks away from the eye, draw the cut as outline, as if the surface were closed there; false = silhouettes only");
  spacing_ = p.getDouble("spacing", 0.0, "fewer overlapping strokes (window units): with chain, of pieces running side by side within this one is drawn; without, pieces starting closer than this to a drawn one are dropped and the rest cut within half of it; 0 = half a particle spacing with chain, every piece without");
  if (c.documenting) return;
  if (!(threshold_ > 0 && threshold_ <= 100)) p.fail("threshold", "'threshold' must be in (0, 100]");
  if (settings_.segments < 1 || settings_.segments > 1000) p.fail("segments", "'segments' must be 1..1000");
  if (!(settings_.length > 0 && settings_.length < 1)) p.fail("length", "'length' must be in (0, 1) window units");
  if (!(spacing_ >= 0 && spacing_ < 1)) p.fail("spacing", "'spacing' must be in [0, 1) window units");
}

std::string ContourBase::fewMarksHint() const {
  std::ostringstream t;
  t << threshold_;
  if (traced_)
    return "its outlines are traced from seen flies with n.e below 'threshold' (" + t.str() +
           ") and from the volume's cells, and drawn where they hide 'min_jump_mm' or more: lower 'min_jump_mm' or "
           "'min_length_mm', or a surface seen only face-on has no outline in this view";
  return "contour pieces start at seen flies with n.e below 'threshold' (" + t.str() +
         ") and run 'segments' x 'length': raise 'threshold', or try method = \"volume\" on a smooth surface";
}

void ContourBase::draw(const SwarmInView& in, MarkList& out) const {
  const Swarm& s = in.swarm;
  if (s.size() == 0) return;
  if (s.isoNormalised < 0)
    badInput("swarm \"" + s.name + "\": contours need flies on an iso-surface (located by InitIsoBruteforce or FindIsoHillclimber)");
  if (constantWidth_) {
    for (const char* f : {"k1", "k2", "kappa1", "kappa2"}) s.require(f, "constant-width contours");
  }
  if (traced_) {
    TracedContourSettings ts;
    ts.threshold = threshold_;
    ts.constantWidth = constantWidth_;
    ts.stepMm = stepMm_;
    ts.fieldScale = fieldScale_;
    ts.minJumpMm = minJumpMm_;
    ts.minLengthMm = minLengthMm_;
    ts.seedCells = seedCells_;
    ts.width = float(width_.points(in));
    drawTracedContours(in, ts, out);
    if (cuts_) drawFromFlies(in, out, true);
    if (suggestive_) {
      SuggestiveContourSettings ss;
      ss.threshold = suggestiveThreshold_;
      ss.minAngleDeg = suggestiveAngle_;
      ss.stepMm = stepMm_;
      ss.scale = scale_;
      ss.width = float(suggestiveWidth_.points(in));
      drawSuggestiveContours(in, ss, out);
    }
    return;
  }
  drawFromFlies(in, out, false);
}

void ContourBase::drawFromFlies(const SwarmInView& in, MarkList& out, bool cutsOnly) const {
  const Swarm& s = in.swarm;
  const Camera& cam = in.view.camera;
  const int threads = resolveThreads(0);
  HatchSettings hs = settings_;
  hs.direction = direction_;
  hs.camera = &cam;
  std::unique_ptr<CurvatureField> field;
  if (direction_ == HatchSettings::Direction::Silhouette) {
    field = std::make_unique<CurvatureField>(in.session, in.volume, scale_, threads);
    hs.curvature = field.get();
  }
  std::vector<uint8_t> facing(s.size());
  for (size_t i = 0; i < s.size(); ++i) facing[i] = Vec3d(s.normal[i]).dot(cam.toEye(Vec3d(s.position[i]))) > 0.0;
  // A piece on the silhouette itself lies among grazing flies the view
  // often hides; snapped, a segment links to the nearest facing fly the view
  // shows (within the field radius), so it is drawn where the silhouette is
  // seen and not where none of its flies is.
  if ((snap_ || cutsOnly) && in.filtered()) hs.linkable = [&facing, &in](uint32_t j) { return facing[j] != 0 && in.visible(j); };
  else hs.linkable = [&facing](uint32_t j) { return facing[j] != 0; };
  hs.domain = in.domain;
  hs.snapToSilhouette = cutsOnly || (chain_ && snap_);
  hs.cutOutlines = cutsOnly || (hs.snapToSilhouette && cuts_);
  const HatchTracer tracer(s, in.volume, s.isoNormalised, hs, in.spacing, threads);

  std::vector<size_t> starts;
  if (!cutsOnly) {
  const double tauMax = threshold_ * in.spacing;
  forEachShownFly(in, true, 0.0, [&](const ShownFly& f) {
    const Vec3d e = cam.toEye(f.position);
    const double ne = f.normal.dot(e);
    if (!constantWidth_) {
      if (ne < threshold_) starts.push_back(f.index);
      return;
    }
    const double a = s.kappa1[f.index] * Vec3d(s.k1[f.index]).dot(e), b = s.kappa2[f.index] * Vec3d(s.k2[f.index]).dot(e);
    const double den = std::sqrt(a * a + b * b);
    if (den > 0 && ne / den < tauMax) starts.push_back(f.index);
  });
  }
  std::vector<HatchTracer::Hatch> traced(starts.size());
  parallelFor(starts.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) traced[k] = tracer.trace(starts[k], false);
  });
  // Pieces nearest the silhouette first, so the ones kept lie on it.
  std::vector<size_t> order(starts.size());
  std::vector<double> ne(starts.size());
  for (size_t k = 0; k < starts.size(); ++k) {
    order[k] = k;
    const Vec3d p(s.position[starts[k]]);
    ne[k] = Vec3d(s.normal[starts[k]]).dot(cam.toEye(p));
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return ne[a] != ne[b] ? ne[a] < ne[b] : a < b; });
  // Unchained pieces are thinned as hatches are. Chained ones are not: cut
  // against each other where they lie end to end on one line, pieces of a
  // straight edge became dashes; chaining keeps one of pieces side by side
  // within the spacing and joins the rest end to end.
  if (spacing_ > 0 && !chain_) {
    EvenSpacing even(spacing_);
    for (size_t k : order) even.accept(traced[k]);
  }
  auto shown = [&](int32_t fly) { return fly >= 0 && (!in.filtered() || in.visible(size_t(fly))); };
  const float width = float(width_.points(in));
  std::vector<PagePoint> line;
  if (!chain_ && !cutsOnly) {
    for (const auto& hatch : traced) drawShownSegments(hatch, cam, shown, width, in.style.colour, out, line);
    return;
  }
  // A piece moved onto the silhouette that the view does not show (the
  // silhouette point behind something, or the grazing flies around it
  // hidden) is traced from its fly instead, as without chaining.
  std::vector<uint8_t> retrace(traced.size(), 0);
  for (size_t k = 0; k < traced.size(); ++k) {
    size_t seen = 0;
    for (int32_t f : traced[k].segmentFly) seen += shown(f);
    retrace[k] = !(hs.snapToSilhouette && in.filtered()) && !traced[k].segmentFly.empty() && 2 * seen < traced[k].segmentFly.size();
  }
  parallelFor(traced.size(), threads, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k)
      if (retrace[k]) traced[k] = tracer.traceAtFly(starts[k], false);
  });
  MarkList pieces;
  if (hs.cutOutlines && direction_ == HatchSettings::Direction::Silhouette) {
    // Where the scan cuts the surface the cut is the outline: the pieces
    // along it go first, so the grazing pieces beside them give way.
    std::vector<size_t> near;
    const double reach = in.spacing > 0 ? in.spacing : settings_.length;
    forEachShownFly(in, true, 0.0, [&](const ShownFly& f) { near.push_back(f.index); });
    std::vector<HatchTracer::Hatch> cuts(near.size());
    parallelFor(near.size(), threads, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) cuts[k] = tracer.traceCut(near[k], reach);
    });
    for (const auto& h : cuts) drawShownSegments(h, cam, shown, width, in.style.colour, pieces, line);
  }
  for (size_t k : order) drawShownSegments(traced[k], cam, shown, width, in.style.colour, pieces, line);
  std::vector<PagePolyline> polylines;
  for (const Mark& m : pieces.marks) {
    PagePolyline pl{{}, m.depth};
    for (uint32_t k = 0; k < m.count; ++k) pl.points.push_back(pieces.point(m, k));
    polylines.push_back(std::move(pl));
  }
  const double pageSpacing = in.pageSpacing() > 0 ? in.pageSpacing() : settings_.length * cam.scale();
  const double cover = std::max(0.5 * pageSpacing, spacing_ * cam.scale());
  const double join = cover + 1.5 * settings_.length * cam.scale();
  for (const PagePolyline& pl : chainStrokes(polylines, cover, join)) out.stroke(pl.points, width, in.style.colour, pl.depth);
}

}  // namespace vf
