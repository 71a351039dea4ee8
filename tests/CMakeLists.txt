# Cross-module and end-to-end tests: they run the ento3d executable.

# ento3d_add_cli_test(NAME SOURCES... [LIBS ...] [LABELS ...] [COST C]): a
# test that runs ento3d (ENTO3D_BINARY) through cli_runner; COST as in
# ento3d_add_test.
function(ento3d_add_cli_test name)
  cmake_parse_arguments(ARG "" "COST" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_COST)
    set(ARG_COST 0)
  endif()
  ento3d_add_test(tests ${name} SOURCES ${ARG_SOURCES} cli_runner.cc
                  LIBS ento3d_core ${ARG_LIBS} COST ${ARG_COST})
  target_compile_definitions(tests_${name}_test PRIVATE
      ENTO3D_BINARY="$<TARGET_FILE:ento3d>")
  add_dependencies(tests_${name}_test ento3d)
  if(ARG_LABELS)
    set_tests_properties(tests/${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# Label "pipeline": tests that run whole pipelines several times over. The
# sanitizer pass of scripts/test leaves them out (ten times slower there;
# the unit tests under them run sanitized); the Release pass runs them all.
ento3d_add_cli_test(cli_bad_input SOURCES cli_bad_input_test.cc)
ento3d_add_cli_test(cli_mesh_bad_input SOURCES cli_mesh_bad_input_test.cc)
# `ento3d eval cloud --align-poses` scores a cloud in a refinement's frame.
ento3d_add_cli_test(cli_eval_align SOURCES cli_eval_align_test.cc LIBS ento3d_synth)
# `ento3d sfm` on Kermit (skips without ../shared/datasets).
ento3d_add_cli_test(cli_sfm SOURCES cli_sfm_test.cc LIBS ento3d_colmap_bridge)
# `ento3d synth` -> `stack` -> `mask` on a small synthetic folder, bad views included.
ento3d_add_cli_test(cli_stack_mask SOURCES cli_stack_mask_test.cc)
# `ento3d run` killed during each step resumes to the same outputs.
ento3d_add_cli_test(run_resume SOURCES run_resume_test.cc LABELS pipeline COST 110)
# `ento3d refine` with the real colmap on a tiny synthetic specimen.
ento3d_add_cli_test(refine_end_to_end SOURCES refine_end_to_end_test.cc
                    LIBS ento3d_colmap_bridge ento3d_synth
                    LABELS "pipeline;quality" COST 25)
# `ento3d acquire --simulate` (GRBL emulator, rendered camera) feeding `ento3d stack`;
# the rendered camera itself is linked in to check what it renders from.
ento3d_add_cli_test(acquire_simulated SOURCES acquire_simulated_test.cc
                    ${PROJECT_SOURCE_DIR}/cli/simulated_camera.cc
                    LIBS nlohmann_json::nlohmann_json ento3d_synth ento3d_rigctl
                    LABELS pipeline COST 17)
# A collection through a real single-node Slurm, started for it by the
# fixture "slurm" (cmake/slurm_fixture.sh); skipped with the reason where no
# cluster can start, failed instead under ENTO3D_REQUIRE_SLURM=1.
ento3d_add_cli_test(batch_slurm SOURCES batch_slurm_test.cc
                    LABELS "pipeline;slurm" COST 60)
set(slurm_fixture_dir ${CMAKE_BINARY_DIR}/test_tmp/slurm_fixture)
add_test(NAME tests/slurm_start
    COMMAND ${PROJECT_SOURCE_DIR}/cmake/slurm_fixture.sh start ${slurm_fixture_dir})
add_test(NAME tests/slurm_stop
    COMMAND ${PROJECT_SOURCE_DIR}/cmake/slurm_fixture.sh stop ${slurm_fixture_dir})
set_tests_properties(tests/slurm_start PROPERTIES FIXTURES_SETUP slurm
    LABELS "pipeline;slurm" TIMEOUT 120)
set_tests_properties(tests/slurm_stop PROPERTIES FIXTURES_CLEANUP slurm
    LABELS "pipeline;slurm" TIMEOUT 60)
set_tests_properties(tests/batch_slurm PROPERTIES FIXTURES_REQUIRED slurm
    ENVIRONMENT "ENTO3D_SLURM_FIXTURE_DIR=${slurm_fixture_dir}")
# `ento3d run` killed during refine resumes to the same refined poses (a
# scene colmap can match; run_resume's is too small for it).
ento3d_add_cli_test(run_resume_refine SOURCES run_resume_refine_test.cc
                    LIBS ento3d_colmap_bridge LABELS pipeline COST 62)
# Label "quality": small versions of the benchmarks with thresholds just
# below today's scores (stacking, masks, dense stereo, mesh, SfM; refine's
# are in refine_end_to_end), so a change that costs quality fails here
# (`ctest -L quality`).
ento3d_add_cli_test(quality SOURCES quality_test.cc
                    LIBS nlohmann_json::nlohmann_json LABELS quality COST 105)
