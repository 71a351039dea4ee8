# Every dependency comes from a Debian package (scripts/setup installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GPHOTO2 REQUIRED IMPORTED_TARGET libgphoto2)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(EXIF REQUIRED IMPORTED_TARGET libexif)
# VLFeat (libvlfeat-dev) has no CMake or pkg-config file.
find_path(VLFEAT_INCLUDE_DIR vl/sift.h REQUIRED)
find_library(VLFEAT_LIBRARY vl REQUIRED)
add_library(VLFeat::vl UNKNOWN IMPORTED)
set_target_properties(VLFeat::vl PROPERTIES
  IMPORTED_LOCATION "${VLFEAT_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${VLFEAT_INCLUDE_DIR}")
# CGAL and PCL are found in mesh/ only: they are heavy and no other module may
# include them.
