# batch: a collection of specimen folders through Slurm job arrays (sbatch,
# squeue, sacct as child processes). Depends on core only.
add_library(ento3d_batch
  batch.cc
  collection.cc
  run_status.cc
  slurm_client.cc
  slurm_script.cc
)
target_link_libraries(ento3d_batch
  PUBLIC ento3d_core
  PRIVATE nlohmann_json::nlohmann_json)

ento3d_add_test(batch batch SOURCES batch_test.cc LIBS ento3d_batch)
