// The DTU / IDR / NeuS camera file cameras_sphere.npz: for each view i,
// world_mat_i = K [R | t] (4x4, last row 0 0 0 1) in DTU's millimetres, and
// scale_mat_i mapping the unit sphere onto the object. K and the pose come
// from an RQ decomposition of P.
#pragma once

#include <filesystem>
#include <string>

#include "core/reconstruction.h"

namespace ento3d {

struct DtuOptions {
  // Express the world in scale_mat's normalised frame (the object's
  // bounding sphere becomes the unit sphere, as IDR and NeuS use it)
  // instead of DTU's millimetres.
  bool unit_sphere = false;
  // Folder holding the images, in view order when sorted by name; empty
  // means "image" or "images" beside the .npz. Gives the names and the
  // size.
  std::filesystem::path images_dir;
  // Image size; 0 reads it from the first image.
  int width = 0;
  int height = 0;
  // Largest skew, as a fraction of fx, dropped when K becomes a PINHOLE
  // camera (the float32 files carry rounding skew of about 1e-7).
  double max_skew_ratio = 1e-4;

  bool Check(std::string* error) const;
};

// One PINHOLE camera and one image per view (ids i + 1), no points. Images
// are named after the sorted image files, or "%06d.png" when there is no
// image folder (then width and height must be given). Throws FileError /
// FormatError naming the file and the entry.
Reconstruction ReadDtuCameras(const std::filesystem::path& npz_path,
                              const DtuOptions& options = {});

}  // namespace ento3d
