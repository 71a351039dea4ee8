# rigctl: the rig's hardware. A GRBL 1.1 motion controller over serial
# (libserialport for ports, termios for ptys), a camera over libgphoto2, and
# the acquisition run that drives them into raw/ + acquisition.json. Depends
# on core only; libgphoto2 and libserialport stay inside their .cc files.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of each shot

add_library(ento3d_rigctl
  acquisition_log.cc
  acquisition_plan.cc
  acquisition_run.cc
  durable_file.cc
  gphoto2_camera.cc
  grbl_controller.cc
  grbl_emulator.cc
  grbl_protocol.cc
  hardware_config.cc
  libserialport_transport.cc
  serial_transport.cc
  termios_transport.cc
)
ento3d_check_alignment(ento3d_rigctl)
target_link_libraries(ento3d_rigctl
  PUBLIC ento3d_core nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE yaml-cpp PkgConfig::GPHOTO2 PkgConfig::SERIALPORT OpenSSL::Crypto)

# A GRBL board on a pty, for trying ento3d acquire without hardware.
add_executable(ento3d-grbl-emulator grbl_emulator_main.cc)
target_link_libraries(ento3d-grbl-emulator PRIVATE ento3d_rigctl)
set_target_properties(ento3d-grbl-emulator PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

foreach(name grbl_protocol grbl_controller hardware_config acquisition_log
             acquisition_run gphoto2_camera)
  ento3d_add_test(rigctl ${name} SOURCES ${name}_test.cc LIBS ento3d_rigctl)
endforeach()
# libgphoto2 loads its camera and port drivers with libltdl while listing
# them and leaks those allocations (about 20,000 small blocks, inside the
# unloaded drivers); our own handles are all freed. LeakSanitizer would fail
# the sanitizer pass on the library's leaks, so this one test runs without
# leak detection (ASan's other checks stay on).
set_tests_properties(rigctl/gphoto2_camera PROPERTIES
  ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
