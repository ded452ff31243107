#include "core/colour.h"

#include <cctype>
#include <cstdlib>

namespace vf {

namespace {

constexpr struct { const char* name; double r, g, b; } kNamed[] = {
    {"black", 0, 0, 0}, {"white", 1, 1, 1}, {"red", 0.8, 0.1, 0.1}, {"green", 0.1, 0.55, 0.2},
    {"blue", 0.1, 0.2, 0.75}, {"grey", 0.5, 0.5, 0.5}, {"gray", 0.5, 0.5, 0.5},
    {"brown", 0.45, 0.28, 0.12}, {"orange", 0.9, 0.5, 0.1}};

}  // namespace

std::string Colour::names() {
  std::string out;
  for (const auto& n : kNamed) out += (out.empty() ? "" : ", ") + std::string(n.name);
  return out;
}

bool Colour::parse(const std::string& text, Colour& out) {
  for (const auto& n : kNamed)
    if (text == n.name) { out = {n.r, n.g, n.b, 1}; return true; }
  if (text.size() != 7 && text.size() != 9) return false;
  if (text[0] != '#') return false;
  for (size_t i = 1; i < text.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(text[i]))) return false;
  auto byte = [&](size_t i) { return std::strtol(text.substr(i, 2).c_str(), nullptr, 16) / 255.0; };
  out = {byte(1), byte(3), byte(5), text.size() == 9 ? byte(7) : 1.0};
  return true;
}

}  // namespace vf
