# Benchmark programs: each prints a table (median of several runs, peak
# memory, core count). Built with the project; run them from build/bench/.
add_executable(daisy_descriptor_bench daisy_descriptor_bench.cc)
target_link_libraries(daisy_descriptor_bench PRIVATE ento3d_daisy_mvs benchmark::benchmark)
add_executable(metrics_bench metrics_bench.cc)
target_link_libraries(metrics_bench PRIVATE ento3d_synth OpenMP::OpenMP_CXX)
add_executable(synth_render_bench synth_render_bench.cc)
target_link_libraries(synth_render_bench PRIVATE ento3d_synth)
add_executable(mesh_bench mesh_bench.cc)
target_link_libraries(mesh_bench PRIVATE ento3d_mesh OpenMP::OpenMP_CXX)
add_executable(stacking_bench stacking_bench.cc)
target_link_libraries(stacking_bench PRIVATE ento3d_stacking ento3d_synth OpenMP::OpenMP_CXX)
