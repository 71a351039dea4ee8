# viewer: the report page. The C++ part (ento3d_viewer) writes
# report/index.html and serves it (`ento3d view`); src/ holds the page's
# three.js viewer, bundled at build time by esbuild (Debian package) from the
# npm packages in node_modules/ (`npm ci` in scripts/setup) into
# share/ento3d/ento3d_viewer.js, which the report inlines.
add_library(ento3d_viewer
  base64.cc
  report_html.cc
  report_page.cc
  report_writer.cc
  static_server.cc
)
target_link_libraries(ento3d_viewer
  PUBLIC ento3d_core
  PRIVATE opencv_imgproc nlohmann_json::nlohmann_json)

set(ENTO3D_VIEWER_BUNDLE ${CMAKE_BINARY_DIR}/share/ento3d/ento3d_viewer.js)
find_program(ENTO3D_ESBUILD esbuild)
if(ENTO3D_ESBUILD AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three/package.json)
  add_custom_command(
    OUTPUT ${ENTO3D_VIEWER_BUNDLE}
    COMMAND ${ENTO3D_ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js --bundle
            --minify --format=iife --target=es2020 --log-level=warning
            --outfile=${ENTO3D_VIEWER_BUNDLE}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DEPENDS src/main.js package-lock.json
    COMMENT "Bundling the report viewer (three.js) with esbuild")
  add_custom_target(ento3d_viewer_bundle ALL DEPENDS ${ENTO3D_VIEWER_BUNDLE})
else()
  message(WARNING "viewer: esbuild or viewer/node_modules missing - the "
          "report is written without its 3D viewer and the browser test "
          "fails. Run scripts/setup, then re-run cmake.")
  add_custom_target(ento3d_viewer_bundle)
endif()

foreach(name base64 report_html report_writer static_server)
  ento3d_add_test(viewer ${name} SOURCES ${name}_test.cc
                  LIBS ento3d_viewer opencv_imgproc nlohmann_json::nlohmann_json)
endforeach()

# The report in a real browser: headless Debian chromium driven by
# playwright-core loads the report of a small synthetic `ento3d run` (not
# in a units-only build, which has no executable).
if(NOT ENTO3D_UNITS_ONLY)
add_test(NAME viewer/browser
  COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/test/report_browser_test.mjs
          --ento3d $<TARGET_FILE:ento3d>
          --work ${CMAKE_BINARY_DIR}/test_tmp/viewer_browser
          --screenshot ${CMAKE_BINARY_DIR}/test_artifacts/report_screenshot.png)
set_tests_properties(viewer/browser PROPERTIES TIMEOUT 900 LABELS pipeline
                     COST 48)
endif()
