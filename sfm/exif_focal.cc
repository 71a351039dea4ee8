#include "sfm/exif_focal.h"

#include <libexif/exif-data.h>

#include <cmath>
#include <memory>

namespace ento3d {
namespace {

// The full frame's diagonal in mm, to which 35 mm equivalents refer.
constexpr double kFullFrameDiagonalMm = 43.2666;

struct ExifDataDeleter {
  void operator()(ExifData* data) const { exif_data_unref(data); }
};

// The first value of `tag` as a number (RATIONAL, SHORT or LONG), or 0.
double TagValue(ExifData* data, ExifTag tag) {
  ExifEntry* entry = exif_data_get_entry(data, tag);
  if (entry == nullptr || entry->components < 1 || entry->data == nullptr)
    return 0.0;
  const ExifByteOrder order = exif_data_get_byte_order(data);
  switch (entry->format) {
    case EXIF_FORMAT_RATIONAL: {
      const ExifRational r = exif_get_rational(entry->data, order);
      return r.denominator == 0 ? 0.0 : double(r.numerator) / r.denominator;
    }
    case EXIF_FORMAT_SHORT:
      return exif_get_short(entry->data, order);
    case EXIF_FORMAT_LONG:
      return exif_get_long(entry->data, order);
    default:
      return 0.0;
  }
}

}  // namespace

std::optional<ExifFocal> ReadExifFocal(const std::filesystem::path& path,
                                       int width, int height) {
  const std::unique_ptr<ExifData, ExifDataDeleter> data(
      exif_data_new_from_file(path.c_str()));
  if (!data || width <= 0 || height <= 0) return std::nullopt;
  ExifFocal out;
  const double focal_mm = TagValue(data.get(), EXIF_TAG_FOCAL_LENGTH);
  const double resolution =
      TagValue(data.get(), EXIF_TAG_FOCAL_PLANE_X_RESOLUTION);
  if (focal_mm > 0 && resolution > 0) {
    // Resolution unit: 2 inch (the default), 3 cm, 4 mm, 5 um.
    double unit_mm = 25.4;
    switch (static_cast<int>(
        TagValue(data.get(), EXIF_TAG_FOCAL_PLANE_RESOLUTION_UNIT))) {
      case 3:
        unit_mm = 10.0;
        break;
      case 4:
        unit_mm = 1.0;
        break;
      case 5:
        unit_mm = 1e-3;
        break;
      default:
        break;
    }
    // The resolution is of the sensor's full image; a smaller copy has
    // proportionally fewer pixels per mm.
    const double original_width =
        TagValue(data.get(), EXIF_TAG_PIXEL_X_DIMENSION);
    const double scale = original_width > 0 ? width / original_width : 1.0;
    out.focal_mm = focal_mm;
    out.focal_px = focal_mm * resolution / unit_mm * scale;
    out.source = "FocalLength x FocalPlaneXResolution";
    return out;
  }
  const double focal_35mm =
      TagValue(data.get(), EXIF_TAG_FOCAL_LENGTH_IN_35MM_FILM);
  if (focal_35mm > 0) {
    out.focal_mm = focal_35mm;
    out.focal_px =
        focal_35mm * std::hypot(width, height) / kFullFrameDiagonalMm;
    out.source = "FocalLengthIn35mmFilm";
    return out;
  }
  return std::nullopt;
}

}  // namespace ento3d
