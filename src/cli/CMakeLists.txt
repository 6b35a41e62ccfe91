# Argument parsing and subcommands. Everything but main.cpp is a library, so tools (benchmarks) can reuse
# the scene loading of the command line.
file(GLOB TETSCAN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TETSCAN_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${CMAKE_CURRENT_SOURCE_DIR}/large_allocations.cpp)
add_library(tetscan_cli STATIC ${TETSCAN_CLI_SOURCES})
target_link_libraries(tetscan_cli PUBLIC tetscan_parallel tetscan_render tetscan_validation tetscan_oracle tetscan_io
                                         tetscan_scene tetscan_mesh tetscan_core CLI11::CLI11 nlohmann_json::nlohmann_json)
# large_allocations.cpp replaces operator new for the executable only (huge pages for large arrays).
add_executable(tetscan main.cpp large_allocations.cpp)
target_link_libraries(tetscan PRIVATE tetscan_cli)
set_target_properties(tetscan PROPERTIES INSTALL_RPATH "$ORIGIN/../${TETSCAN_INSTALL_MODULE_DIR}")
install(TARGETS tetscan RUNTIME DESTINATION bin)
