#pragma once
// Helpers of the eval_logger unit tests: temporary files and file bytes.
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <string>

namespace hvt::eval_logger::testing {

inline std::string TempPath(const std::string& leaf) {
  static const std::string dir = [] {
    char t[] = "/tmp/hvt_eval_logger_test.XXXXXX";
    return std::string(mkdtemp(t));
  }();
  return dir + "/" + leaf;
}

inline std::string Bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace hvt::eval_logger::testing
