// [annotations] (styles/annotations.h): scale_bar = { length_mm, position },
// legend = true, legend_position, font_pt, and [[annotations.label]] tables
// with `text`, `at` (patient mm), `on`, `snap_mm`, `leader` and `position`.
#include <string>

#include "core/error.h"
#include "scene/scene_parse.h"

namespace vf::scene_parse {

void parseAnnotations(Scene& s, const toml::node* node) {
  if (!node) return;
  if (!node->is_table()) badInput(lineOf(s.file, *node) + ": 'annotations' must be a table: [annotations]");
  const toml::table& t = *node->as_table();
  Params p(&t, s.file, "[annotations]");
  AnnotationSettings& a = s.annotations;
  p.declare("scale_bar", "table or bool", "{ length_mm = 10, position = \"bottom-left\" }: a bar of that many patient mm at the view's scale (orthographic; perspective: at the focus)");
  p.declare("label", "array of tables", "[[annotations.label]] text = \"...\", at = [x, y, z] (patient mm), on, snap_mm, leader, position: a label beside the drawing with a leader to the visible fly nearest at");
  a.legend = p.getBool("legend", false, "the swarms' names with a swatch of their colour and kind of mark");
  a.legendPosition = p.getString("legend_position", "top-right", std::string("corner of the legend: ") + annotationPositions());
  a.fontPt = p.getDouble("font_pt", 8.0, std::string("text size in points (font: ") + kAnnotationFont + ")");
  p.checkAllUsed();
  if (!isAnnotationPosition(a.legendPosition))
    p.fail("legend_position", "'legend_position' must be one of " + std::string(annotationPositions()) + ", got \"" +
                                  a.legendPosition + "\"");
  if (!(a.fontPt >= 3 && a.fontPt <= 72)) p.fail("font_pt", "'font_pt' must be in 3..72 points");
  if (const toml::node* bar = t.get("scale_bar")) {
    a.barLocation = p.location("scale_bar") + ": [annotations]";
    if (bar->is_boolean()) {
      a.scaleBar = **bar->as_boolean();
    } else if (bar->is_table()) {
      Params b(bar->as_table(), s.file, "[annotations] scale_bar");
      a.scaleBar = true;
      a.barLengthMm = b.getDouble("length_mm", 10.0, "the bar's length in patient millimetres");
      a.barPosition = b.getString("position", "bottom-left", std::string("corner: ") + annotationPositions());
      b.checkAllUsed();
      if (!(a.barLengthMm > 0 && a.barLengthMm < 1e5)) b.fail("length_mm", "'length_mm' must be a positive length in mm");
      if (!isAnnotationPosition(a.barPosition))
        b.fail("position", "'position' must be one of " + std::string(annotationPositions()) + ", got \"" +
                               a.barPosition + "\"");
    } else {
      p.fail("scale_bar", "'scale_bar' must be true or { length_mm = 10, position = \"bottom-left\" }");
    }
  }
  if (const toml::node* labels = t.get("label")) {
    if (!labels->is_array_of_tables()) p.fail("label", "'label' must be [[annotations.label]] tables");
    size_t n = 0;
    for (const auto& e : *labels->as_array()) {
      const toml::table& lt = *e.as_table();
      Params l(&lt, s.file, "[[annotations.label]] " + std::to_string(++n));
      AnnotationSettings::Label label;
      label.text = l.getString("text", "", "the label's text");
      l.declare("at", "array", "[x, y, z]: the point it names, patient mm (LPS); the anchor is the visible fly nearest it");
      label.on = l.getString("on", "", "the swarm whose visible flies the anchor snaps to (default: any swarm's)");
      label.snapMm = l.getDouble("snap_mm", 15.0, "how far from 'at' the anchor may snap, patient mm");
      label.leader = l.getBool("leader", true, "a leader line to the anchor; false: none, and the label is drawn even with no anchor");
      l.declare("position", "array", "[x_mm, y_mm]: the text's left baseline end by hand, page mm from the top-left corner (default: laid out beside the drawing)");
      label.location = l.location(lt.contains("at") ? "at" : "");
      l.checkAllUsed();
      if (label.text.empty()) l.fail("text", "a label needs a non-empty 'text'");
      if (!(label.snapMm >= 0 && label.snapMm < 1e5)) l.fail("snap_mm", "'snap_mm' must be a length in mm, 0 or more");
      label.at = vec3(l, lt, "at");
      if (const toml::node* pos = lt.get("position")) {
        const toml::array* arr = pos->as_array();
        if (!arr || arr->size() != 2 || !(*arr)[0].is_number() || !(*arr)[1].is_number())
          l.fail("position", "'position' must be [x_mm, y_mm], page mm from the top-left corner");
        label.position = {(*arr)[0].value<double>().value_or(0.0), (*arr)[1].value<double>().value_or(0.0)};
        label.hasPosition = true;
      }
      a.labels.push_back(std::move(label));
    }
  }
}

}  // namespace vf::scene_parse
