# Argument parsing and subcommands only.
file(GLOB TETSCAN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tetscan ${TETSCAN_CLI_SOURCES})
target_link_libraries(tetscan PRIVATE tetscan_parallel tetscan_render tetscan_validation tetscan_oracle tetscan_io
                                      tetscan_scene tetscan_mesh tetscan_core CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS tetscan RUNTIME DESTINATION bin)
