# core: the types every module speaks. Eigen and OpenCV (core, imgcodecs)
# publicly; yaml-cpp only inside rig_config_io.cc.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/core/version.h)

add_library(ento3d_core
  atomic_file.cc
  camera.cc
  camera_models.cc
  image_files.cc
  image_io.cc
  logging.cc
  mesh_topology.cc
  option_set.cc
  ply_io.cc
  point_cloud.cc
  principal_axes.cc
  progress.cc
  reconstruction.cc
  rig_config_io.cc
  rig_model.cc
  rigid3.cc
  subprocess.cc
)
ento3d_check_alignment(ento3d_core)
target_include_directories(ento3d_core PUBLIC
  ${PROJECT_SOURCE_DIR}
  ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(ento3d_core
  PUBLIC Eigen3::Eigen opencv_core opencv_imgcodecs
  PRIVATE yaml-cpp)

foreach(name atomic_file camera_models progress reconstruction rig_config
             rig_model rigid3 ply_io image_files image_io point_cloud principal_axes subprocess
             mesh_topology option_set)
  ento3d_add_test(core ${name} SOURCES ${name}_test.cc LIBS ento3d_core)
endforeach()
