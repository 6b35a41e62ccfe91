# The OpenImageIO module (io/image_codec.h): loaded by the executables with dlopen, not linked, so that
# the ~260 libraries OpenImageIO pulls in are mapped only when an image is read or written. Debian's
# OpenImageIO CMake config points at a missing opencv4 include directory, so use its pkg-config file.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(tetscan_oiio MODULE oiio_image_codec.cpp)
target_include_directories(tetscan_oiio PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tetscan_oiio PRIVATE PkgConfig::OIIO)
# Next to nothing else in the build tree: every executable's build run path points here (CMakeLists.txt).
set_target_properties(tetscan_oiio PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${TETSCAN_MODULE_DIR})
install(TARGETS tetscan_oiio LIBRARY DESTINATION ${TETSCAN_INSTALL_MODULE_DIR})
