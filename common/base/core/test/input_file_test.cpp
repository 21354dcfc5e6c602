#include "hvt/core/input_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "hvt/core/error.hpp"
#include "hvt/core/messages.hpp"

namespace hvt::core {
namespace {

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/input_file_test_" + std::to_string(::getpid()) + "_" + name;
}

std::string Write(const std::string& name, const std::string& content) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

std::string Message(const std::string& path) {
  try {
    ReadTextFile(path, "--config");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReadTextFile, ReturnsTheContentOfATextFile) {
  const std::string path = Write("ok.json", "{\"duration\": 2}\n");
  EXPECT_EQ(ReadTextFile(path, "--config"), "{\"duration\": 2}\n");
  EXPECT_NO_THROW(CheckTextFile(path, "--config"));
  std::remove(path.c_str());
}

TEST(ReadTextFile, AcceptsUtf8Text) {
  const std::string path = Write("utf8.csv", "t,x\n# Kraft \xc3\xbc\xe2\x80\x94\n");
  EXPECT_NO_THROW(ReadTextFile(path, "--reference"));
  std::remove(path.c_str());
}

TEST(ReadTextFile, RefusesADirectoryNamingTheFlag) {
  const std::string m = Message(::testing::TempDir());
  EXPECT_NE(m.find("--config"), std::string::npos) << m;
  EXPECT_NE(m.find("is a directory"), std::string::npos) << m;
}

TEST(ReadTextFile, RefusesAMissingFile) {
  const std::string m = Message(TempPath("missing.json"));
  EXPECT_NE(m.find("cannot read"), std::string::npos) << m;
  EXPECT_NE(m.find("No such file"), std::string::npos) << m;
}

TEST(ReadTextFile, RefusesABinaryFileShowingAtMost40PrintableCharacters) {
  std::string bytes =
      "\x7f"
      "ELF\x02\x01\x01";
  bytes += std::string(3, '\0');
  for (int i = 0; i < 2000; ++i) bytes += static_cast<char>(i * 37);
  const std::string path = Write("binary.bin", bytes);
  const std::string m = Message(path);
  EXPECT_NE(m.find("is not a text file"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";
  for (char c : m) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "printable only: " << m;
  const auto open = m.find("starts with \"");
  ASSERT_NE(open, std::string::npos);
  EXPECT_LE(m.size() - open, std::string("starts with \"").size() + 40 + 3 + 2);
  EXPECT_THROW(CheckTextFile(path, "--record"), InputError);
  std::remove(path.c_str());
}

TEST(ReadTextFile, RefusesInvalidUtf8) {
  const std::string path = Write("latin1.csv", "t,x\n0,\xff\xfe\n");
  EXPECT_NE(Message(path).find("is not a text file"), std::string::npos);
  std::remove(path.c_str());
}

TEST(Printable, ReplacesControlAndHighBytesAndCuts) {
  EXPECT_EQ(Printable("a\xff\nb"), "a??b");
  EXPECT_EQ(Printable(std::string(50, 'x')), std::string(40, 'x') + "...");
}

TEST(UserName, AcceptsLettersDigitsUnderscoreAndHyphen) {
  EXPECT_TRUE(IsValidUserName("trainer"));
  EXPECT_TRUE(IsValidUserName("student_2-A"));
  EXPECT_TRUE(IsValidUserName(std::string(15, 'a')));
}

TEST(UserName, RefusesEmptyLongAndOtherCharacters) {
  EXPECT_FALSE(IsValidUserName(""));
  EXPECT_FALSE(IsValidUserName(std::string(16, 'a')));
  EXPECT_FALSE(IsValidUserName("tr\xff"));
  EXPECT_FALSE(IsValidUserName("a b"));
  EXPECT_FALSE(IsValidUserName("a\"b"));
  EXPECT_FALSE(IsValidUserName("a/b"));
}

}  // namespace
}  // namespace hvt::core
