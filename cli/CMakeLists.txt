# cli: the ento3d executable; wires the modules into subcommands.
add_executable(ento3d
  main.cc
  info_command.cc
  rig_command.cc
)
target_link_libraries(ento3d PRIVATE ento3d_core CLI11::CLI11)
set_target_properties(ento3d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
