#include "contact/contact_law.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace porescale {

ContactLawRegistry& ContactLawRegistry::instance() {
  static ContactLawRegistry registry;
  return registry;
}

std::unique_ptr<ContactLaw> ContactLawRegistry::create(const std::string& name) const {
  auto it = factories_.find(name);
  if (it == factories_.end())
    throw Error(fmt::format("unknown contact law '{}' (known: {})", name, fmt::join(names(), ", ")));
  return it->second();
}

std::vector<std::string> ContactLawRegistry::names() const {
  std::vector<std::string> n;
  for (const auto& [k, v] : factories_) n.push_back(k);
  return n;
}

}  // namespace porescale
