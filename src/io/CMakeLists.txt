# Image files (through the OpenImageIO module in oiio/, loaded with dlopen: io/image_codec.h), statistics
# and other outputs.
add_subdirectory(oiio)
tetscan_folder_library(tetscan_io)
target_link_libraries(tetscan_io ${tetscan_io_SCOPE} tetscan_core nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# Whatever links the library loads the module: build it first.
add_dependencies(tetscan_io tetscan_oiio)
