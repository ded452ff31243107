// A swarm that draws (next to) nothing says so: one warning line naming the
// swarm, its visualiser, what it drew against what the view shows of it, and
// the parameter to change (Visualiser::fewMarksHint). Without it a scene
// whose threshold misses its surface writes an empty layer without a word.
#pragma once
#include <string>

namespace vf {

struct MarkList;
struct SwarmInView;
class Visualiser;

// The warning for one swarm in one view, or "" when its marks are enough:
// - no mark at all while it has flies;
// - dots and hatches: fewer flies marked than 1 % of the flies seen (a
//   stroke counts as its length in particle spacings);
// - outlines (Visualiser::drawsOutlines): less ink than 1 % of the outline
//   a round surface of that many seen flies has (2√(πN) spacings), since an
//   outline grows with the square root of the flies, not with their number.
std::string fewMarksWarning(const SwarmInView& in, const Visualiser& v, const std::string& type, const MarkList& marks);

}  // namespace vf
