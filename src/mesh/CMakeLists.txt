# Mesh model, readers and face table. No heavy dependencies: zlib only.
tetscan_folder_library(tetscan_mesh)
target_link_libraries(tetscan_mesh ${tetscan_mesh_SCOPE} tetscan_core)
if(tetscan_mesh_SCOPE STREQUAL "PUBLIC")
  target_link_libraries(tetscan_mesh PRIVATE ZLIB::ZLIB)
endif()
