# libFuzzer targets (docs/fuzzing.md): one executable per fuzz/<name>_fuzzer.cpp, built with clang's
# -fsanitize=fuzzer and ASan+UBSan. Configured by tools/fuzz into build-fuzz; needs clang (libFuzzer ships with it).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TETSCAN_BUILD_FUZZERS needs clang (libFuzzer); configure with CC=clang-14 CXX=clang++-14 "
                      "or run tools/fuzz, which does")
endif()

# UBSan findings abort (so libFuzzer records them as crashes) instead of printing and going on.
set(TETSCAN_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The project libraries the fuzzers exercise get coverage instrumentation and the sanitizers too: without
# -fsanitize=fuzzer-no-link libFuzzer would see no coverage inside the readers it is meant to explore.
foreach(lib tetscan_core tetscan_mesh tetscan_validation tetscan_scene tetscan_render tetscan_oracle)
  get_target_property(type ${lib} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${TETSCAN_FUZZ_SANITIZERS})
    # Whatever links an instrumented library (the fuzzers, and also the CLI, the tools and the other
    # executables of a full `cmake --build build-fuzz`) links the sanitizer and coverage runtimes with it.
    target_link_options(${lib} INTERFACE -fsanitize=fuzzer-no-link ${TETSCAN_FUZZ_SANITIZERS})
  endif()
endforeach()

# What each target links: the readers only need tetscan_mesh; the validator target also the CGAL validation
# and the renderer's frame setup; the render target the production renderer and the oracle.
set(TETSCAN_FUZZ_LIBS_validate tetscan_validation tetscan_render tetscan_scene)
# The render check also traces exact rays with CGAL's rationals (fuzz_exact_ray.h).
find_package(CGAL REQUIRED)
set(TETSCAN_FUZZ_LIBS_render tetscan_oracle tetscan_render tetscan_validation tetscan_scene CGAL::CGAL)
set(TETSCAN_FUZZ_LIBS_gunzip ZLIB::ZLIB)

file(GLOB TETSCAN_FUZZER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzzer.cpp)
set(TETSCAN_FUZZERS)
foreach(src ${TETSCAN_FUZZER_SOURCES})
  get_filename_component(exe ${src} NAME_WE)
  string(REGEX REPLACE "_fuzzer$" "" name ${exe})
  add_executable(${exe} ${src})
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${exe} PRIVATE -fsanitize=fuzzer ${TETSCAN_FUZZ_SANITIZERS})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer ${TETSCAN_FUZZ_SANITIZERS})
  target_link_libraries(${exe} PRIVATE ${TETSCAN_FUZZ_LIBS_${name}} tetscan_mesh tetscan_core nlohmann_json::nlohmann_json)
  list(APPEND TETSCAN_FUZZERS ${exe})
endforeach()
# `cmake --build build-fuzz --target fuzzers` builds every fuzzer and only the libraries they use.
add_custom_target(fuzzers DEPENDS ${TETSCAN_FUZZERS})
