#include "hvt/core/messages.hpp"

namespace hvt::core {

Name MakeName(std::string_view s) noexcept {
  Name n{};
  SetText(n, s);
  return n;
}

std::string_view NameView(const Name& n) noexcept { return TextView(n); }

bool IsValidUserName(std::string_view name) noexcept {
  if (name.empty() || name.size() >= kNameLength) return false;
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

uint32_t UserId(std::string_view name) noexcept {
  uint32_t h = 2166136261u;
  for (unsigned char c : name) {
    h ^= c;
    h *= 16777619u;
  }
  return h;
}

}  // namespace hvt::core
