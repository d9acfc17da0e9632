#include "model/ModelConfig.hpp"

#include "core/Error.hpp"

namespace lcpr {

std::string variantName(Variant variant) {
  switch (variant) {
    case Variant::Lcpr:
      return "lcpr";
    case Variant::LcprI:
      return "lcpr-i";
    case Variant::LcprL:
      return "lcpr-l";
  }
  return "lcpr";
}

Variant parseVariant(const std::string& name) {
  if (name == "lcpr") return Variant::Lcpr;
  if (name == "lcpr-i") return Variant::LcprI;
  if (name == "lcpr-l") return Variant::LcprL;
  throw Error::at("variant '" + name + "'", "unknown network variant (choose lcpr, lcpr-i or lcpr-l)");
}

}  // namespace lcpr
