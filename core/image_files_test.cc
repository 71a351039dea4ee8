#include "core/image_files.h"

#include <gtest/gtest.h>

namespace ento3d {
namespace {

TEST(ImageFiles, ExtensionsInAnyCase) {
  for (const char* name : {"a.png", "b.JPG", "c.jpeg", "d.Tif", "e.TIFF"})
    EXPECT_TRUE(HasImageExtension(name)) << name;
  for (const char* name : {"a.bmp", "b.png.txt", "c", "d.pn", "\xe9.\xc9png"})
    EXPECT_FALSE(HasImageExtension(name)) << name;
}

}  // namespace
}  // namespace ento3d
