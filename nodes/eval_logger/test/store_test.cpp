#include "store.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "test_util.hpp"

namespace hvt::eval_logger {
namespace {

using testing::Bytes;
using testing::TempPath;

std::string Scalar(sqlite3* db, const std::string& sql) { return Query(db, sql).rows.at(0).at(0); }

// One HapticState row of `user`, in its own transaction.
void InsertState(Store& s, const char* user, uint64_t seq, uint8_t vendor = 0,
                 uint8_t strategy = 0) {
  s.Begin();
  Stamped<core::HapticStateMsg> m;
  m.msg.user_name = core::MakeName(user);
  m.msg.sequence_number = seq;
  m.msg.vendor = vendor;
  m.msg.strategy = strategy;
  s.Insert(m, 0);
  s.Commit();
}

void MakeForeignDatabase(const std::string& path, int version) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE other(x); INSERT INTO other VALUES(1);", nullptr, nullptr,
               nullptr);
  sqlite3_exec(db, ("PRAGMA user_version=" + std::to_string(version)).c_str(), nullptr, nullptr,
               nullptr);
  sqlite3_close(db);
}

TEST(EvalLoggerStore, CreatesTheVersionedSchemaInWalMode) {
  Store s(TempPath("new.db"), Store::Mode::kWrite);
  EXPECT_EQ(Scalar(s.db(), "PRAGMA user_version"), std::to_string(kSchemaVersion));
  EXPECT_EQ(Scalar(s.db(), "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(s.Meta("schema").value_or(""), kSchemaName);
}

TEST(EvalLoggerStore, ReopensItsOwnDatabaseAndKeepsTheRows) {
  const std::string path = TempPath("reopen.db");
  {
    Store s(path, Store::Mode::kWrite);
    InsertState(s, "a", 7);
  }
  Store s(path, Store::Mode::kWrite);
  EXPECT_EQ(Scalar(s.db(), "SELECT seq FROM haptic_state"), "7");
}

TEST(EvalLoggerStore, StoresThePublishersVendorAndStrategy) {
  Store s(TempPath("vendor.db"), Store::Mode::kWrite);
  InsertState(s, "a", 1, 2, 5);
  EXPECT_EQ(Scalar(s.db(), "SELECT vendor || ',' || strategy FROM haptic_state"), "2,5");
}

// A version-1 file (before vendor and strategy): read as it is, and migrated in place when
// opened for writing — its rows kept, the new columns NULL in them.
TEST(EvalLoggerStore, MigratesAVersion1FileByAddingColumnsAndKeepsItsRows) {
  const std::string path = TempPath("v1.db");
  {
    Store s(path, Store::Mode::kWrite);
    InsertState(s, "old", 11);
    ASSERT_EQ(sqlite3_exec(s.db(),
                           "ALTER TABLE haptic_state DROP COLUMN strategy; ALTER TABLE "
                           "haptic_state DROP COLUMN vendor; PRAGMA user_version=1;",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
  }
  {
    Store r(path, Store::Mode::kRead);
    EXPECT_EQ(r.migrated_from(), 0);
    EXPECT_EQ(Scalar(r.db(), "PRAGMA user_version"), "1");
    EXPECT_EQ(Scalar(r.db(), "SELECT seq FROM haptic_state"), "11");
  }
  Store s(path, Store::Mode::kWrite);
  EXPECT_EQ(s.migrated_from(), 1);
  EXPECT_EQ(Scalar(s.db(), "PRAGMA user_version"), std::to_string(kSchemaVersion));
  InsertState(s, "new", 12, 1);
  EXPECT_EQ(Scalar(s.db(),
                   "SELECT group_concat(user_name || ':' || seq || ':' || ifnull(vendor, 'null'))"
                   " FROM haptic_state"),
            "old:11:null,new:12:1");
}

TEST(EvalLoggerStore, RefusesAnotherSchemaVersionAndLeavesTheFileUntouched) {
  const std::string path = TempPath("v7.db");
  MakeForeignDatabase(path, 7);
  const std::string before = Bytes(path);
  try {
    Store s(path, Store::Mode::kWrite);
    FAIL() << "opened";
  } catch (const DatabaseError& e) {
    EXPECT_NE(std::string(e.what()).find("version 7"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Bytes(path), before);
}

TEST(EvalLoggerStore, RefusesOurSchemaWithATableMissingAndLeavesTheFileUntouched) {
  const std::string path = TempPath("cut.db");
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_exec(
      db,
      ("CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT); INSERT INTO meta "
       "VALUES('schema','" +
       std::string(kSchemaName) + "'); PRAGMA user_version=" + std::to_string(kSchemaVersion) + ";")
          .c_str(),
      nullptr, nullptr, nullptr);
  sqlite3_close(db);
  const std::string before = Bytes(path);
  try {
    Store s(path, Store::Mode::kWrite);
    FAIL() << "opened";
  } catch (const DatabaseError& e) {
    EXPECT_NE(std::string(e.what()).find("no table 'haptic_state'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Bytes(path), before);
}

TEST(EvalLoggerStore, RefusesAnUnversionedForeignDatabase) {
  const std::string path = TempPath("v0.db");
  MakeForeignDatabase(path, 0);
  const std::string before = Bytes(path);
  EXPECT_THROW(Store(path, Store::Mode::kWrite), DatabaseError);
  EXPECT_EQ(Bytes(path), before);
}

TEST(EvalLoggerStore, RefusesAFileThatIsNotSqlite) {
  const std::string path = TempPath("text.db");
  std::ofstream(path) << "user,trial\nA,1\n";
  const std::string before = Bytes(path);
  EXPECT_THROW(Store(path, Store::Mode::kWrite), DatabaseError);
  EXPECT_EQ(Bytes(path), before);
}

TEST(EvalLoggerStore, RefusesACorruptDatabaseAndLeavesItUntouched) {
  const std::string path = TempPath("corrupt.db");
  {
    Store s(path, Store::Mode::kWrite);
    s.Begin();
    for (int i = 0; i < 2000; ++i) {
      Stamped<core::HapticStateMsg> m;
      m.msg.user_name = core::MakeName("a");
      m.msg.sequence_number = i;
      s.Insert(m, 0);
    }
    s.Commit();
    sqlite3_wal_checkpoint_v2(s.db(), nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
  }
  std::string bytes = Bytes(path);
  ASSERT_GT(bytes.size(), 40000u);
  for (std::size_t i = 8192; i < bytes.size() - 4096; i += 3) bytes[i] = '\x5a';
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_THROW(Store(path, Store::Mode::kWrite), DatabaseError);
  EXPECT_EQ(Bytes(path), bytes);
  // The refusal leaves the folder as it was: no -wal/-shm beside the file (SQLite creates
  // them even for the read-only look at a WAL-mode file).
  struct stat st;
  EXPECT_NE(::stat((path + "-wal").c_str(), &st), 0) << "a -wal file was left behind";
  EXPECT_NE(::stat((path + "-shm").c_str(), &st), 0) << "a -shm file was left behind";
}

TEST(EvalLoggerStore, UnwritablePathIsAnInputError) {
  try {
    Store s("/nonexistent/folder/x.db", Store::Mode::kWrite);
    FAIL() << "opened";
  } catch (const DatabaseError&) {
    FAIL() << "not a database problem";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/x.db"), std::string::npos);
  }
  EXPECT_THROW(Store(TempPath("missing.db"), Store::Mode::kRead), core::InputError);
}

TEST(EvalLoggerStore, NonFiniteValuesAreStoredAsReceivedAndFlagged) {
  Store s(TempPath("nan.db"), Store::Mode::kWrite);
  Stamped<core::HapticStateMsg> m;
  m.msg.user_name = core::MakeName("a");
  m.msg.measured_force = {1.0, 2.0, std::numeric_limits<double>::quiet_NaN()};
  m.msg.linear_velocity = {std::numeric_limits<double>::infinity(), 0, 0};
  s.Begin();
  s.Insert(m, kFlagNonFinite);
  s.Commit();
  const QueryResult r = Query(s.db(), "SELECT fz IS NULL, vx, flags FROM haptic_state");
  EXPECT_EQ(r.rows[0][0], "1");  // NaN is stored as NULL by SQLite
  EXPECT_EQ(r.rows[0][1], "Inf");
  EXPECT_EQ(r.rows[0][2], "1");
  const auto samples = s.TrialSamples("a", -1, 1, {0, 0, 1});
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_TRUE(std::isnan(samples[0].thrust_N));
}

}  // namespace
}  // namespace hvt::eval_logger
