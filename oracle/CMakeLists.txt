# The independent reference renderer: Embree per-tetrahedron ray casting and high-precision integration.
# Depends on mesh/ (loading) and scene/ (camera, transfer function definitions) only.
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
tetscan_folder_library(tetscan_oracle)
target_include_directories(tetscan_oracle ${tetscan_oracle_SCOPE} ${PROJECT_SOURCE_DIR})
target_link_libraries(tetscan_oracle ${tetscan_oracle_SCOPE} tetscan_scene tetscan_mesh)
if(tetscan_oracle_SCOPE STREQUAL "PUBLIC")
  target_link_libraries(tetscan_oracle PRIVATE embree TBB::tbb)
endif()
