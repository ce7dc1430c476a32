#include "bellman/tools/drawing/picture_format.h"

#include <gtest/gtest.h>

#include "bellman/mdp/base/error.h"

namespace bellman {
namespace {

TEST(PictureFormatOfPath, TheExtensionNamesTheFormatInAnyCase) {
  EXPECT_EQ(PictureFormatOfPath("a/b.SVG"), PictureFormat::kSvg);
  EXPECT_EQ(PictureFormatOfPath("values.png"), PictureFormat::kPng);
  EXPECT_THROW(PictureFormatOfPath("values.jpg"), InvalidInput);
  EXPECT_THROW(PictureFormatOfPath("values"), InvalidInput);
}

}  // namespace
}  // namespace bellman
