// Inputs that crashed (or would have crashed) a reader of the data layer, kept as tests (issue 38;
// docs/fuzz.md). Each must end in a clear t4t::Error naming the file.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/data/label_maps.h"
#include "test_util.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

// name2label.json with class ids beyond int: get<int>() wrapped 2147483648 to INT_MIN and the
// "minus 1" for <UNK> overflowed (UBSan: signed integer overflow); the others wrap or are negative.
TEST(FuzzRegression, StanfordClassIdsBeyondIntAreOutOfRange) {
  TempDir tmp;
  write_file_atomically(tmp.path() / "semantic_labels.json", "[\"wall_1_office_1_3\"]");
  for (const char* id : {"2147483648", "-2147483648", "4294967296", "-9223372036854775808", "18446744073709551615",
                         "9223372036854775807", "255", "-1"}) {
    write_file_atomically(tmp.path() / "name2label.json", std::string("{\"wall\": ") + id + "}");
    try {
      StanfordLabelMap map(tmp.path());
      ADD_FAILURE() << "class id " << id << " was accepted";
    } catch (const Error& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("name2label.json")) << id;
      EXPECT_THAT(std::string(e.what()), HasSubstr("out of range")) << id;
    }
  }
  write_file_atomically(tmp.path() / "name2label.json", "{\"wall\": 254}");
  EXPECT_EQ(StanfordLabelMap(tmp.path()).class_of_index(0), 253);
}

}  // namespace
}  // namespace t4t
