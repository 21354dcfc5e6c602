#include "hvt/core/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hvt/core/error.hpp"

namespace hvt::core {

namespace {

constexpr std::size_t kSniffBytes = 64 * 1024;

// Length of the UTF-8 sequence that starts with `lead`, 0 if it cannot start one.
std::size_t Utf8Length(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xc2 && lead <= 0xdf) return 2;
  if (lead >= 0xe0 && lead <= 0xef) return 3;
  if (lead >= 0xf0 && lead <= 0xf4) return 4;
  return 0;
}

// True when `s` (possibly cut in the middle of a sequence at its end) holds no NUL and only
// well-formed UTF-8.
bool LooksLikeText(std::string_view s, bool cut) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0) return false;
    const std::size_t n = Utf8Length(c);
    if (n == 0) return false;
    if (i + n > s.size()) return cut;  // a sequence cut by the sniff window
    for (std::size_t k = 1; k < n; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return false;
    }
    i += n;
  }
  return true;
}

void CheckPath(const std::string& path, const std::string& what) {
  struct stat st {};
  if (path.empty()) throw InputError(what + ": empty file name");
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(what + ": cannot read '" + Printable(path, 200) +
                     "': " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) {
    throw InputError(what + ": '" + Printable(path, 200) + "' is a directory, not a file");
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputError(what + ": '" + Printable(path, 200) + "' is not a regular file");
  }
}

void CheckText(const std::string& path, const std::string& what, std::string_view head, bool cut) {
  if (!LooksLikeText(head, cut)) {
    throw InputError(what + ": '" + Printable(path, 200) +
                     "' is not a text file (it starts with \"" + Printable(head) + "\")");
  }
}

}  // namespace

std::string Printable(std::string_view s, std::size_t max) {
  std::string out;
  for (char ch : s.substr(0, max)) {
    const auto u = static_cast<unsigned char>(ch);
    out += (u >= 0x20 && u < 0x7f) ? ch : '?';
  }
  if (s.size() > max) out += "...";
  return out;
}

std::string ReadTextFile(const std::string& path, const std::string& what) {
  CheckTextFile(path, what);  // the first 64 KiB only: a large binary file is not read whole
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw InputError(what + ": cannot read '" + Printable(path, 200) +
                     "': " + std::strerror(errno));
  }
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) throw InputError(what + ": cannot read '" + Printable(path, 200) + "'");
  return s.str();
}

void CheckTextFile(const std::string& path, const std::string& what) {
  CheckPath(path, what);
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw InputError(what + ": cannot read '" + Printable(path, 200) +
                     "': " + std::strerror(errno));
  }
  std::string head(kSniffBytes, '\0');
  f.read(head.data(), static_cast<std::streamsize>(head.size()));
  const auto n = static_cast<std::size_t>(f.gcount());
  const bool cut = n == head.size();
  head.resize(n);
  CheckText(path, what, head, cut);
}

}  // namespace hvt::core
