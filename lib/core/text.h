// The small text helpers every header parser needs, in one place so they
// agree on what whitespace is and on how untrusted text reaches a message.
#pragma once
#include <charconv>
#include <algorithm>
#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace vf {

inline bool isSpace(char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; }

inline std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && isSpace(s[b])) ++b;
  while (e > b && isSpace(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

inline std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Whitespace-separated words.
inline std::vector<std::string> words(std::string_view s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isSpace(s[i])) ++i;
    const size_t b = i;
    while (i < s.size() && !isSpace(s[i])) ++i;
    if (i > b) out.emplace_back(s.substr(b, i - b));
  }
  return out;
}

inline bool startsWith(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}
inline bool endsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Header text can be arbitrary bytes (a binary file given by mistake), and
// messages must stay one printable line, so quote a cleaned copy of at most
// 60 characters.
// A number as briefly as it reads back exactly ("0", "0.0005", "1e-12"),
// for messages that quote what the user wrote: std::to_string's fixed six
// decimals print 0.0000001 as "0.000000".
inline std::string formatNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

inline std::string quoteText(std::string_view s, char quote = '\'') {
  std::string out(1, quote);
  for (size_t i = 0; i < s.size() && i < 60; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > 60) out += "...";
  return out + quote;
}

}  // namespace vf
