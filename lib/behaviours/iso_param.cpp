#include "behaviours/iso_param.h"

#include "core/error.h"

namespace vf {

IsoParam IsoParam::read(Params& p, const std::string& key, const std::string& help) {
  IsoParam iso;
  const std::string text = p.getIsoText(key, "", help);
  iso.site = p.site(key);
  if (text.empty()) return iso;
  try {
    iso.value = IsoValue::parse(text);
  } catch (const Error& e) {
    p.fail(key, e.what());
  }
  iso.given = true;
  return iso;
}

double IsoParam::resolve(const Volume& v) const { return v.checkedIso(value, site); }

}  // namespace vf
