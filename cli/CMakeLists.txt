# cli: the ento3d executable; wires the modules into subcommands.
add_executable(ento3d
  main.cc
  info_command.cc
  rig_command.cc
  synth_command.cc
  eval_command.cc
  colmap_commands.cc
  densify_command.cc
  posed_views.cc
  mesh_commands.cc
  stacking_commands.cc
  refine_command.cc
  batch_commands.cc
  acquire_command.cc
  simulated_camera.cc
  run_commands.cc
  report_commands.cc
  sfm_command.cc
)
target_link_libraries(ento3d PRIVATE ento3d_core ento3d_synth CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(ento3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(ento3d PRIVATE ento3d_colmap_bridge ento3d_daisy_mvs ento3d_mesh ento3d_stacking ento3d_batch)
target_link_libraries(ento3d PRIVATE ento3d_rigctl)
target_link_libraries(ento3d PRIVATE ento3d_pipeline ento3d_viewer)
add_dependencies(ento3d ento3d_viewer_bundle)
target_link_libraries(ento3d PRIVATE ento3d_sfm)
