#pragma once
/// The one way a page's JSON is written: every string that reaches it from outside (a URL, a
/// header, a body, a DDS string field, a file name) may hold any bytes, and nlohmann's dump
/// throws type_error 316 on invalid UTF-8 — on a web server's thread that ends the process.
///
///  * Dump(j): nlohmann's dump with error_handler replace (invalid UTF-8 → U+FFFD), never
///    throws for a string's bytes.
///  * Quote(s): s as a JSON string literal (quotes included), for frames formatted by hand.
///  * ValidName / ShownName: a user name from DDS is valid under the product's rule
///    (core::IsValidUserName: 1-15 bytes of [A-Za-z0-9_-]); any other is shown with every
///    other byte as \xNN (plain ASCII, safe in HTML and JSON) and flagged by the caller.
///  * Printable(s): s for a log line, control and non-ASCII bytes as \xNN, cut at `max`.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "hvt/core/messages.hpp"

namespace hvt::web {

inline std::string Dump(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

inline std::string Quote(std::string_view s) { return Dump(nlohmann::json(std::string(s))); }

inline bool NameByte(char c) noexcept {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

/// The product's user-name rule (core::IsValidUserName: 1-15 characters of [A-Za-z0-9_-]).
inline bool ValidName(std::string_view s) noexcept { return core::IsValidUserName(s); }

namespace detail {
inline void AppendHex(std::string& out, unsigned char c) {
  static const char* const kHex = "0123456789abcdef";
  out += "\\x";
  out += kHex[c >> 4];
  out += kHex[c & 15];
}
}  // namespace detail

inline std::string ShownName(std::string_view s) {
  if (ValidName(s)) return std::string(s);
  std::string out;
  for (char c : s.substr(0, 63)) {
    if (NameByte(c)) {
      out += c;
    } else {
      detail::AppendHex(out, static_cast<unsigned char>(c));
    }
  }
  return out.empty() ? std::string("(empty)") : out;
}

inline std::string Printable(std::string_view s, std::size_t max = 200) {
  std::string out;
  for (char c : s.substr(0, max)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f && c != '\\') {
      out += c;
    } else {
      detail::AppendHex(out, u);
    }
  }
  if (s.size() > max) out += "...";
  return out;
}

}  // namespace hvt::web
