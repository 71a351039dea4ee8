# Benchmark programs: each prints a table (median of several runs, peak
# memory, core count). Built with the project; run them from build/bench/.
# Their flags are parsed with CLI11 (bench/bench_cli.h): --help lists them,
# a usage error exits with 2. daisy_descriptor_bench has Google Benchmark's.
add_executable(daisy_descriptor_bench daisy_descriptor_bench.cc)
target_link_libraries(daisy_descriptor_bench PRIVATE ento3d_daisy_mvs benchmark::benchmark)
add_executable(daisy_mvs_bench daisy_mvs_bench.cc)
target_link_libraries(daisy_mvs_bench PRIVATE ento3d_daisy_mvs ento3d_synth CLI11::CLI11)
add_executable(metrics_bench metrics_bench.cc)
target_link_libraries(metrics_bench PRIVATE ento3d_synth OpenMP::OpenMP_CXX CLI11::CLI11)
add_executable(synth_render_bench synth_render_bench.cc)
target_link_libraries(synth_render_bench PRIVATE ento3d_synth CLI11::CLI11)
add_executable(mesh_bench mesh_bench.cc)
target_link_libraries(mesh_bench PRIVATE ento3d_mesh OpenMP::OpenMP_CXX CLI11::CLI11)
add_executable(stacking_bench stacking_bench.cc)
target_link_libraries(stacking_bench PRIVATE ento3d_stacking ento3d_synth OpenMP::OpenMP_CXX CLI11::CLI11)
add_executable(mesh_quality_bench mesh_quality_bench.cc mesh_quality_truth.cc mesh_raster.cc)
target_link_libraries(mesh_quality_bench PRIVATE ento3d_mesh ento3d_synth OpenMP::OpenMP_CXX CLI11::CLI11)
# The synthetic tracks of sfm's tests express the true rig in the
# parameters the adjustment estimates.
add_executable(refine_bench refine_bench.cc ${PROJECT_SOURCE_DIR}/sfm/synthetic_tracks.cc)
target_link_libraries(refine_bench PRIVATE ento3d_colmap_bridge ento3d_sfm ento3d_synth CLI11::CLI11)
add_executable(usfm_bench usfm_bench.cc sequence_dataset.cc)
target_link_libraries(usfm_bench PRIVATE ento3d_sfm ento3d_colmap_bridge ento3d_synth CLI11::CLI11)
target_compile_definitions(usfm_bench PRIVATE ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}")
add_executable(feature_repeatability_bench feature_repeatability_bench.cc sequence_dataset.cc)
target_link_libraries(feature_repeatability_bench PRIVATE ento3d_sfm ento3d_colmap_bridge ento3d_synth CLI11::CLI11)
target_compile_definitions(feature_repeatability_bench PRIVATE ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}")
add_executable(refine_temple_bench refine_temple_bench.cc)
target_link_libraries(refine_temple_bench PRIVATE ento3d_colmap_bridge ento3d_sfm ento3d_synth CLI11::CLI11)
target_compile_definitions(refine_temple_bench PRIVATE ENTO3D_DATASETS_DIR="${ENTO3D_DATASETS_DIR}")
add_executable(dense_real_bench dense_real_bench.cc)
target_link_libraries(dense_real_bench PRIVATE ento3d_daisy_mvs ento3d_colmap_bridge OpenMP::OpenMP_CXX CLI11::CLI11)
