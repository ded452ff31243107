#include "styles/mark_size.h"

#include <cstdlib>
#include <sstream>

#include "styles/visualiser.h"

namespace vf {

bool MarkSize::parse(const std::string& text, MarkSize& out) {
  const char* s = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s) return false;
  std::string unit(end);
  unit.erase(0, unit.find_first_not_of(' '));
  unit.erase(unit.find_last_not_of(' ') + 1);
  if (unit.empty() || unit == "pt") out = {v, false};
  else if (unit == "mm") out = {v * 72.0 / 25.4, false};
  else if (unit == "spacing" || unit == "spacings") out = {v, true};
  else return false;
  return true;
}

std::string MarkSize::text() const {
  std::ostringstream o;
  o << value << (inSpacings ? " spacing" : " pt");
  return o.str();
}

double MarkSize::points(const SwarmInView& in) const { return inSpacings ? value * in.pageSpacing() : value; }

MarkSize MarkSize::read(Params& p, const std::string& key, const std::string& def, const std::string& help) {
  const std::string text = p.getNumberOrText(key, def, "size", help);
  MarkSize m;
  if (!parse(text, m))
    p.fail(key, "'" + key + "' must be a size: points, or a string such as \"0.2 mm\", \"0.6 pt\" or "
                "\"0.4 spacing\", got \"" + text + "\"");
  if (!(m.value > 0) || m.value > 1000) p.fail(key, "'" + key + "' must be positive (and under 1000), got \"" + text + "\"");
  return m;
}

}  // namespace vf
