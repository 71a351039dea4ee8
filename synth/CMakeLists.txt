# synth: ground-truth specimens rendered from the rig, and the metrics that
# score every step against them. Depends on core only.

# --- scene and renderer (synth/scene*, synth/render*, synth/specimen_folder*)
set(SYNTH_RENDER_SOURCES
)
# --- metrics (synth/metrics*, synth/*_metrics*)
set(SYNTH_METRICS_SOURCES
)

add_library(ento3d_synth ${SYNTH_RENDER_SOURCES} ${SYNTH_METRICS_SOURCES} truth_io.cc)
target_link_libraries(ento3d_synth PUBLIC ento3d_core opencv_imgproc PRIVATE OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json)

# --- tests: renderer
# --- tests: metrics
