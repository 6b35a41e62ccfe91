# Camera, transfer function and the production integrators.
tetscan_folder_library(tetscan_scene)
target_link_libraries(tetscan_scene ${tetscan_scene_SCOPE} tetscan_mesh nlohmann_json::nlohmann_json)
