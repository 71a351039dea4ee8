# pipeline: `ento3d run`'s orchestration - which steps a specimen folder
# needs, the stamps that decide what is up to date, running each step as a
# child process with its log, logs/run.json, and the `pipeline:` section of
# rig.yaml. It is a library of its own rather than code in cli/ because
# docs/design.md keeps cli free of algorithms, and deciding what is stale, what
# to run and how to resume after a kill is logic that needs unit tests. It
# depends on core only: the steps themselves are reached through the ento3d
# executable, never by linking the sibling modules.
add_library(ento3d_pipeline
  child_process.cc
  pipeline_config.cc
  pipeline_runner.cc
  run_state.cc
  step_plan.cc
  step_progress.cc
  step_stamp.cc
)
target_link_libraries(ento3d_pipeline
  PUBLIC ento3d_core
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp)

foreach(name child_process pipeline_config pipeline_runner step_plan
             step_progress step_stamp)
  ento3d_add_test(pipeline ${name} SOURCES ${name}_test.cc
                  LIBS ento3d_pipeline nlohmann_json::nlohmann_json)
endforeach()
