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
)
target_link_libraries(ento3d PRIVATE ento3d_core ento3d_synth CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(ento3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(ento3d PRIVATE ento3d_colmap_bridge ento3d_daisy_mvs ento3d_mesh ento3d_stacking)
