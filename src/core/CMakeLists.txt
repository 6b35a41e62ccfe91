tetscan_folder_library(tetscan_core)
target_include_directories(tetscan_core ${tetscan_core_SCOPE} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tetscan_core ${tetscan_core_SCOPE} Threads::Threads)
