#include "hvt/identification/csv.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "hvt/core/error.hpp"

namespace hvt::identification {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    [[maybe_unused]] const auto unexpected = ParseCsv(text, "trial.csv");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(IdentCsv, ParsesHeaderAndNumbersWithSpacesAndCrlf) {
  const CsvTable t = ParseCsv("t, x ,f\r\n0,1e-3,+2\r\n0.001,-2.5,3\r\n\r\n", "a.csv");
  ASSERT_EQ(t.header.size(), 3u);
  EXPECT_EQ(t.header[1], "x");
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_DOUBLE_EQ(t.Column("x")[0], 1e-3);
  EXPECT_DOUBLE_EQ(t.Column("f")[0], 2.0);
  EXPECT_DOUBLE_EQ(t.Column("x")[1], -2.5);
}

TEST(IdentCsv, RejectsNonNumericCellNamingRowAndColumn) {
  const std::string e = ErrorOf("t,x,f\n0,1,2\n1,abc,3\n");
  EXPECT_NE(e.find("trial.csv: row 2 (line 3), column 'x': 'abc' is not a number"),
            std::string::npos)
      << e;
}

TEST(IdentCsv, RejectsNanAndInf) {
  EXPECT_NE(ErrorOf("t,x\n0,nan\n").find("row 1 (line 2), column 'x': 'nan' is not finite"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,1\n1,-inf\n").find("row 2"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,1e999\n").find("out of the range"), std::string::npos);
}

TEST(IdentCsv, RejectsRaggedRowsEmptyCellsAndBadSigns) {
  EXPECT_NE(ErrorOf("t,x\n0,1\n1\n").find("row 2 (line 3): has 1 cells, the header has 2"),
            std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,\n").find("empty cell"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,+-1\n").find("not a number"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,\"1\"\n").find("not a number"), std::string::npos);
}

TEST(IdentCsv, RejectsEmptyFileMissingDataAndBadHeader) {
  EXPECT_NE(ErrorOf("").find("empty file"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n").find("no data rows"), std::string::npos);
  EXPECT_NE(ErrorOf("t,,x\n1,2,3\n").find("column 2 has an empty name"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x,x\n1,2,3\n").find("duplicate column name 'x'"), std::string::npos);
  EXPECT_NE(ErrorOf("t,x\n0,1\n\n1,2\n").find("empty line inside the data"), std::string::npos);
}

TEST(IdentCsv, MissingColumnNamesTheFileAndTheColumnsPresent) {
  const CsvTable t = ParseCsv("t,x\n0,1\n", "b.csv");
  try {
    t.Column("f");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_STREQ(e.what(), "b.csv: missing column 'f' (columns: t,x)");
  }
}

TEST(IdentCsv, ReadFileReportsUnreadableFile) {
  EXPECT_THROW(ReadCsvFile("/nonexistent/dir/trial.csv"), core::InputError);
}

TEST(IdentCsv, WriteThenReadRoundTripsExactly) {
  CsvTable t;
  t.header = {"t", "f"};
  t.columns = {{0.0, 0.1, 1.0 / 3.0}, {1e-300, -2.5, 123456.789}};
  const std::string path = ::testing::TempDir() + "/ident_roundtrip.csv";
  WriteCsvFile(path, t);
  const CsvTable r = ReadCsvFile(path);
  ASSERT_EQ(r.rows(), 3u);
  for (std::size_t c = 0; c < 2; ++c) {
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(r.columns[c][k], t.columns[c][k]);
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace hvt::identification
