#include <gtest/gtest.h>

#include "hal/storage.hpp"

namespace revisit::hal {
namespace {

TEST(BlobName, AcceptsShortAsciiNames) {
  EXPECT_TRUE(is_valid_blob_name("map"));
  EXPECT_TRUE(is_valid_blob_name("map-v1.bin"));
  EXPECT_TRUE(is_valid_blob_name("A_9"));
  EXPECT_TRUE(is_valid_blob_name("0123456789012345678901234567890"));  // 31
}

TEST(BlobName, RejectsEmptyLongOrPathNames) {
  EXPECT_FALSE(is_valid_blob_name(nullptr));
  EXPECT_FALSE(is_valid_blob_name(""));
  EXPECT_FALSE(is_valid_blob_name("01234567890123456789012345678901"));  // 32
  EXPECT_FALSE(is_valid_blob_name("../map"));
  EXPECT_FALSE(is_valid_blob_name("a b"));
}

}  // namespace
}  // namespace revisit::hal
