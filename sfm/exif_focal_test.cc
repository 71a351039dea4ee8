#include "sfm/exif_focal.h"

#include <gtest/gtest.h>
#include <libexif/exif-data.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "core/test_util.h"

namespace ento3d {
namespace {

constexpr ExifByteOrder kOrder = EXIF_BYTE_ORDER_INTEL;

// Adds `tag` to the EXIF sub-IFD with one value of `format`.
void AddTag(ExifData* data, ExifTag tag, ExifFormat format, double value) {
  ExifEntry* entry = exif_entry_new();
  entry->tag = tag;
  entry->format = format;
  entry->components = 1;
  entry->size = exif_format_get_size(format);
  entry->data = static_cast<unsigned char*>(std::calloc(1, entry->size));
  if (format == EXIF_FORMAT_RATIONAL) {
    const ExifRational r = {static_cast<ExifLong>(std::lround(value * 100)),
                            100};
    exif_set_rational(entry->data, kOrder, r);
  } else if (format == EXIF_FORMAT_SHORT) {
    exif_set_short(entry->data, kOrder, static_cast<ExifShort>(value));
  } else {
    exif_set_long(entry->data, kOrder, static_cast<ExifLong>(value));
  }
  exif_content_add_entry(data->ifd[EXIF_IFD_EXIF], entry);
  exif_entry_unref(entry);
}

struct Tag {
  ExifTag tag;
  ExifFormat format;
  double value;
};

// A 640x480 JPEG at `path` whose APP1 segment holds `tags`.
void WriteJpegWithExif(const std::filesystem::path& path,
                       const std::vector<Tag>& tags) {
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 30)),
               jpeg);
  ExifData* data = exif_data_new();
  exif_data_set_byte_order(data, kOrder);
  for (const Tag& t : tags) AddTag(data, t.tag, t.format, t.value);
  unsigned char* blob = nullptr;
  unsigned int size = 0;
  exif_data_save_data(data, &blob, &size);  // starts "Exif\0\0"
  exif_data_unref(data);
  ASSERT_GT(size, 6u);
  std::ofstream out(path, std::ios::binary);
  const unsigned int length = size + 2;
  const unsigned char app1[] = {0xFF,
                                0xD8,
                                0xFF,
                                0xE1,
                                static_cast<unsigned char>(length >> 8),
                                static_cast<unsigned char>(length & 0xFF)};
  out.write(reinterpret_cast<const char*>(app1), sizeof(app1));
  out.write(reinterpret_cast<const char*>(blob), size);
  // The encoded image after its own start-of-image marker.
  out.write(reinterpret_cast<const char*>(jpeg.data()) + 2, jpeg.size() - 2);
  std::free(blob);
}

TEST(ExifFocal, SensorPitchGivesTheFocalInPixelsOfTheImageAsStored) {
  const auto dir = testing::FreshTempDir("exif_focal");
  // 5.4 mm on a sensor of 100 px per mm (1000 per cm), shot 1280 px wide
  // and stored at 640: 5.4 * 100 / 2 = 270 px.
  WriteJpegWithExif(
      dir / "pitch.jpg",
      {{EXIF_TAG_FOCAL_LENGTH, EXIF_FORMAT_RATIONAL, 5.4},
       {EXIF_TAG_FOCAL_PLANE_X_RESOLUTION, EXIF_FORMAT_RATIONAL, 1000},
       {EXIF_TAG_FOCAL_PLANE_RESOLUTION_UNIT, EXIF_FORMAT_SHORT, 3},
       {EXIF_TAG_PIXEL_X_DIMENSION, EXIF_FORMAT_LONG, 1280},
       {EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM, EXIF_FORMAT_SHORT, 28}});
  const auto focal = ReadExifFocal(dir / "pitch.jpg", 640, 480);
  ASSERT_TRUE(focal.has_value());
  EXPECT_NEAR(focal->focal_px, 270.0, 1e-9);
  EXPECT_NEAR(focal->focal_mm, 5.4, 1e-9);
  EXPECT_EQ(focal->source, "FocalLength x FocalPlaneXResolution");
  // The image really is a JPEG with it.
  EXPECT_EQ(cv::imread((dir / "pitch.jpg").string()).cols, 640);
}

TEST(ExifFocal, ThirtyFiveMillimetreEquivalentRefersToTheDiagonal) {
  const auto dir = testing::FreshTempDir("exif_focal_35");
  WriteJpegWithExif(
      dir / "35mm.jpg",
      {{EXIF_TAG_FOCAL_LENGTH, EXIF_FORMAT_RATIONAL, 5.4},
       {EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM, EXIF_FORMAT_SHORT, 28}});
  const auto focal = ReadExifFocal(dir / "35mm.jpg", 640, 480);
  ASSERT_TRUE(focal.has_value());
  // 28 mm on the 43.27 mm full-frame diagonal; 800 px of diagonal here.
  EXPECT_NEAR(focal->focal_px, 28.0 * 800.0 / 43.2666, 1e-6);
  EXPECT_EQ(focal->source, "FocalLengthIn35mmFilm");
}

TEST(ExifFocal, NoExifOrNoFocalTagsGiveNothing) {
  const auto dir = testing::FreshTempDir("exif_focal_none");
  cv::imwrite((dir / "plain.jpg").string(), cv::Mat(48, 64, CV_8UC1));
  EXPECT_FALSE(ReadExifFocal(dir / "plain.jpg", 64, 48).has_value());
  // A focal length without the sensor's size fixes nothing in pixels.
  WriteJpegWithExif(dir / "mm_only.jpg",
                    {{EXIF_TAG_FOCAL_LENGTH, EXIF_FORMAT_RATIONAL, 5.4}});
  EXPECT_FALSE(ReadExifFocal(dir / "mm_only.jpg", 640, 480).has_value());
  EXPECT_FALSE(ReadExifFocal(dir / "missing.jpg", 640, 480).has_value());
}

// Bundler's Kermit sequence states its camera's pixel pitch.
TEST(ExifFocal, KermitSequence) {
  const std::filesystem::path image =
      std::filesystem::path(ENTO3D_DATASETS_DIR) / "sfm/kermit/kermit000.jpg";
  if (!std::filesystem::exists(image))
    GTEST_SKIP() << "no Kermit sequence at " << image
                 << " (../shared/datasets absent)";
  const auto focal = ReadExifFocal(image, 640, 480);
  ASSERT_TRUE(focal.has_value());
  // Bundler's own solution (results.example/bundle.out) has 688 px.
  EXPECT_NEAR(focal->focal_px, 688.0, 0.05 * 688.0);
}

}  // namespace
}  // namespace ento3d
