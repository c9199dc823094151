// Durable writes (issue 38): the atomic writer fsyncs the file before the rename and the folder
// after it; the sync helpers that appended files (event logs) use name what they could not sync.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "test_util.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

TEST(FsSync, SyncHelpersNameWhatTheyCannotSync) {
  TempDir tmp;
  const fs::path file = tmp.path() / "log.jsonl";
  write_file_atomically(file, "{}\n");
  EXPECT_NO_THROW(sync_file(file));
  EXPECT_NO_THROW(sync_directory(tmp.path()));
  EXPECT_NO_THROW(sync_directory(""));  // the current folder, for a bare file name
  try {
    sync_file(tmp.path() / "missing.jsonl");
    ADD_FAILURE() << "a missing file was synced";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("missing.jsonl"));
  }
  try {
    sync_directory(tmp.path() / "no_such_folder");
    ADD_FAILURE() << "a missing folder was synced";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("no_such_folder"));
  }
  EXPECT_THROW(sync_directory(file), Error);  // a file is not a folder
}

TEST(FsSync, AtomicWritesLeaveTheWholeFileAndNoTemporaries) {
  TempDir tmp;
  const fs::path file = tmp.path() / "sub" / "snapshot.pth";
  for (int i = 0; i < 20; ++i) write_file_atomically(file, std::string(1000 + i, static_cast<char>('a' + i % 26)));
  EXPECT_EQ(read_file(file), std::string(1019, static_cast<char>('a' + 19 % 26)));
  int entries = 0;
  for (const auto& e : fs::directory_iterator(file.parent_path())) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "snapshot.pth");
  }
  EXPECT_EQ(entries, 1);
}

}  // namespace
}  // namespace t4t
