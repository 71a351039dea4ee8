# stacking: focus slices -> all-in-focus views (stack), and specimen masks
# (mask). Depends on core only; OpenCV's video module for ECC alignment.
add_library(ento3d_stacking
  background_model.cc
  focus_fusion.cc
  focus_measure.cc
  gain_field.cc
  laplacian_pyramid.cc
  mask_folder.cc
  slice_alignment.cc
  stack_folder.cc
  specimen_mask.cc
  stack_view.cc
  synthetic_stack.cc
)
target_link_libraries(ento3d_stacking
  PUBLIC ento3d_core opencv_imgproc opencv_video
  PRIVATE OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

foreach(name slice_alignment focus_measure focus_fusion specimen_mask)
  ento3d_add_test(stacking ${name} SOURCES ${name}_test.cc LIBS ento3d_stacking)
endforeach()
ento3d_add_test(stacking stack_folder SOURCES stack_folder_test.cc
                LIBS ento3d_stacking nlohmann_json::nlohmann_json)
