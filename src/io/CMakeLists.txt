# The only OpenImageIO code. Debian's OpenImageIO CMake config points at a missing opencv4 include
# directory, so use its pkg-config file.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
tetscan_folder_library(tetscan_io)
target_link_libraries(tetscan_io ${tetscan_io_SCOPE} tetscan_core nlohmann_json::nlohmann_json)
if(tetscan_io_SCOPE STREQUAL "PUBLIC")
  target_link_libraries(tetscan_io PRIVATE PkgConfig::OIIO)
endif()
