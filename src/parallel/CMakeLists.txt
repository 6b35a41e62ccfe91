# Workload histograms and partitioners (pure), exchange and gather (the only MPI code).
find_package(MPI REQUIRED COMPONENTS CXX)
tetscan_folder_library(tetscan_parallel)
target_link_libraries(tetscan_parallel ${tetscan_parallel_SCOPE} tetscan_render)
if(tetscan_parallel_SCOPE STREQUAL "PUBLIC")
  target_link_libraries(tetscan_parallel PRIVATE MPI::MPI_CXX)
endif()
if(tetscan_parallel_SCOPE STREQUAL "PUBLIC")
  # The work model file (data/work-model.json, written by tools/calibrate_work_model) and its reader.
  target_link_libraries(tetscan_parallel PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(tetscan_parallel PRIVATE TETSCAN_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
