// The detached data of an NRRD header (.nhdr): one "data file", a LIST of
// files after the header, or a printf-style "%d" pattern with min, max, step
// and an optional sub-dimension. The count must match the sizes, and every
// name is confined to the header's folder (resolveDataFile) as it is made,
// so a huge but consistent pattern stops at its first missing file.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file_io.h"
#include "core/text.h"
#include "volume/loaders/nrrd_internal.h"

namespace vf::nrrd {

namespace {

int parseSubdim(const Header& h, const Field& f, const std::string& word, int dimension) {
  long long n = 0;
  if (!parseInt(word, n) || n < 1 || n > dimension)
    badInput(at(h, f.line), "data file: sub-dimension " + quoteText(word, '"') +
                                " must be an integer from 1 to " + std::to_string(dimension));
  return static_cast<int>(n);
}

// A "%d"-style pattern, validated so formatting cannot misbehave.
struct NamePattern {
  std::string before, after;
  bool zeroPad = false;
  int width = 0;
};

std::optional<NamePattern> parseNamePattern(const std::string& s) {
  NamePattern p;
  bool found = false;
  for (size_t i = 0; i < s.size(); ++i) {
    std::string& part = found ? p.after : p.before;
    if (s[i] != '%') { part += s[i]; continue; }
    if (i + 1 < s.size() && s[i + 1] == '%') { part += '%'; ++i; continue; }
    if (found) return std::nullopt;
    size_t j = i + 1;
    if (j < s.size() && s[j] == '0') { p.zeroPad = true; ++j; }
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j])) && p.width < 1000)
      p.width = p.width * 10 + (s[j++] - '0');
    if (j >= s.size() || (s[j] != 'd' && s[j] != 'i' && s[j] != 'u')) return std::nullopt;
    found = true;
    i = j;
  }
  if (!found) return std::nullopt;
  return p;
}

std::string formatName(const NamePattern& p, long long n) {
  std::string digits = std::to_string(n < 0 ? -n : n);
  std::string sign = n < 0 ? "-" : "";
  size_t len = digits.size() + sign.size();
  size_t pad = static_cast<size_t>(p.width) > len ? p.width - len : 0;
  std::string number = p.zeroPad ? sign + std::string(pad, '0') + digits
                                  : std::string(pad, ' ') + sign + digits;
  return p.before + number + p.after;
}

uint64_t filesNeeded(const Layout& l, int subdim) {
  uint64_t n = 1;
  for (int i = subdim; i < l.dimension; ++i) n *= l.sizes[i];
  return n;
}

void checkFileCount(const Header& h, const Layout& l, int line, uint64_t count, int subdim) {
  uint64_t needed = filesNeeded(l, subdim);
  if (count != needed)
    badInput(at(h, line), "data file names " + std::to_string(count) + " files but sizes with " +
                              std::to_string(subdim) + " axes per file need " +
                              std::to_string(needed));
}

std::string locateDataFile(const Header& h, int line, const std::string& name) {
  if (name == "-") badInput(at(h, line), "data file \"-\" (standard input) is not supported");
  return resolveDataFile(h.path, "line " + std::to_string(line), name, h.allowOutsideData);
}

std::vector<std::string> patternFiles(const Header& h, const Layout& l, const Field& f,
                                      const std::vector<std::string>& words, int& subdim) {
  auto pattern = parseNamePattern(words[0]);
  long long lo = 0, hi = 0, step = 0;
  if (!pattern || !parseInt(words[1], lo) || !parseInt(words[2], hi) || !parseInt(words[3], step))
    badInput(at(h, f.line), "data file: expected \"pattern min max step [subdim]\" with one %d "
                            "in the pattern, got " + quoteText(f.value, '"'));
  const long long limit = 1000000000;  // keeps the arithmetic below from overflowing
  if (std::max({std::llabs(lo), std::llabs(hi), std::llabs(step)}) > limit)
    badInput(at(h, f.line), "data file: min, max and step must lie within +-" +
                                std::to_string(limit));
  if (step == 0 || (step > 0 && hi < lo) || (step < 0 && hi > lo))
    badInput(at(h, f.line), "data file: step " + std::to_string(step) + " never goes from " +
                                std::to_string(lo) + " to " + std::to_string(hi));
  subdim = words.size() == 5 ? parseSubdim(h, f, words[4], l.dimension) : l.dimension - 1;
  checkFileCount(h, l, f.line, static_cast<uint64_t>((hi - lo) / step) + 1, subdim);
  // Locating as we go stops at the first missing file instead of first
  // building every name a huge (but consistent) header implies.
  std::vector<std::string> paths;
  for (long long n = lo; step > 0 ? n <= hi : n >= hi; n += step)
    paths.push_back(locateDataFile(h, f.line, formatName(*pattern, n)));
  return paths;
}

bool looksLikePattern(const std::vector<std::string>& words) {
  long long n = 0;
  return (words.size() == 4 || words.size() == 5) && words[0].find('%') != std::string::npos &&
         parseInt(words[1], n) && parseInt(words[2], n) && parseInt(words[3], n);
}

}  // namespace

DataFiles findDataFiles(const Header& h, const Layout& l) {
  DataFiles d;
  const Field* f = findField(h, "data file");
  if (!f) {
    if (!h.dataOffset)
      badInput(h.path, "no data: the header has no \"data file\" field and no blank line "
                       "followed by attached data");
    d.subdim = l.dimension;
    return d;
  }
  d.line = f->line;
  auto words = vf::words(f->value);
  if (words.empty()) badInput(at(h, f->line), "data file is empty");
  if (isListDataFile(f->value) && words.size() <= 2) {
    d.subdim = words.size() == 2 ? parseSubdim(h, *f, words[1], l.dimension) : l.dimension - 1;
    checkFileCount(h, l, f->line, h.listedFiles.size(), d.subdim);
    for (const auto& n : h.listedFiles) d.paths.push_back(locateDataFile(h, f->line, n));
  } else if (looksLikePattern(words)) {
    d.paths = patternFiles(h, l, *f, words, d.subdim);
  } else {
    d.subdim = l.dimension;
    d.paths.push_back(locateDataFile(h, f->line, f->value));  // a lone name may contain spaces
  }
  return d;
}

}  // namespace vf::nrrd
