cmake_minimum_required(VERSION 3.22)
project(tetscan VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(TETSCAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TETSCAN_BUILD_TESTS "Build the test suite" ON)
option(TETSCAN_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra)
if(CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo" OR CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_options(-O2)
  # Functions and loops on fixed boundaries: without them an unrelated edit that shifts the hot loops moved the
  # row loop by 2 to 4%, more than most changes measured; with them mostly by under 1% (docs/performance.md,
  # "What the twelfth session measured", "Code layout").
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-falign-functions=64 -falign-loops=32)
  endif()
endif()
if(TETSCAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # ASan intercepts dlopen, so the image module's lookup runs as libasan's, whose search path does not include the
  # executables' DT_RUNPATH (which applies only to the object that calls dlopen): every image read or write failed
  # with "cannot load the image module". An old-style DT_RPATH of the executable applies to every lookup.
  add_link_options(-Wl,--disable-new-dtags)
endif()

# One library per source folder: every .cpp in it. A folder holding only headers is an INTERFACE library.
function(tetscan_folder_library name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(sources)
    add_library(${name} STATIC ${sources})
    set(${name}_SCOPE PUBLIC PARENT_SCOPE)
  else()
    add_library(${name} INTERFACE)
    set(${name}_SCOPE INTERFACE PARENT_SCOPE)
  endif()
endfunction()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)

# The OpenImageIO module (src/io/image_codec.h) is loaded with dlopen through the executables' run path:
# in the build tree every executable looks in TETSCAN_MODULE_DIR; installed, tetscan looks in
# ../lib/tetscan next to its bin folder.
set(TETSCAN_MODULE_DIR ${CMAKE_BINARY_DIR}/lib)
set(TETSCAN_INSTALL_MODULE_DIR lib/tetscan)
set(CMAKE_BUILD_RPATH ${TETSCAN_MODULE_DIR})

# Each folder under src/ is one library target; data flows core -> mesh -> scene -> render -> parallel,
# with io and cli at the edges (see docs/design.md).
add_subdirectory(src/core)
add_subdirectory(src/mesh)
add_subdirectory(src/mesh/validation)
add_subdirectory(src/scene)
add_subdirectory(src/io)
add_subdirectory(src/render)
add_subdirectory(src/parallel)
add_subdirectory(oracle)
add_subdirectory(src/cli)
add_subdirectory(tools)

if(TETSCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TETSCAN_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
