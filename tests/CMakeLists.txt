# One GoogleTest executable per tests/*_test.cpp; ctest sees every TEST through gtest_discover_tests.
# Tests that need ../shared/data skip with a message when it is absent (TETSCAN_SHARED_DATA).
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(CGAL REQUIRED) # exact rationals: the independent reference of pixel_rays_test
include(GoogleTest)

file(GLOB TETSCAN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(TETSCAN_TEST_LIBS tetscan_parallel tetscan_render tetscan_validation tetscan_oracle tetscan_io tetscan_scene
    tetscan_mesh tetscan_core GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json rapidcheck rapidcheck_gtest CGAL::CGAL)

foreach(src ${TETSCAN_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${TETSCAN_TEST_LIBS})
  target_compile_definitions(${name} PRIVATE
    TETSCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TETSCAN_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    TETSCAN_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data"
    TETSCAN_BIN="$<TARGET_FILE:tetscan>"
    TETSCAN_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(${name} tetscan)
  # Under -DTETSCAN_SANITIZE=ON two suites need the sanitizers told what they test: the replacement of operator new
  # must see impossible sizes fail as null (ASan aborts on them by default), and the processes mpirun starts leak
  # Open MPI's own allocations at exit, from plugins unloaded before LeakSanitizer can name them (so no suppression
  # file can match them); the same code is leak-checked in the single-process tests.
  set(sanitizer_env "")
  if(TETSCAN_SANITIZE AND name STREQUAL "large_allocations_test")
    set(sanitizer_env ENVIRONMENT "ASAN_OPTIONS=allocator_may_return_null=1")
  elseif(TETSCAN_SANITIZE AND name STREQUAL "mpi_render_test")
    set(sanitizer_env ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ${sanitizer_env})
endforeach()

# The executable's replacement of operator new (src/cli/large_allocations.cpp), tested in a process of its own.
target_sources(large_allocations_test PRIVATE ${PROJECT_SOURCE_DIR}/src/cli/large_allocations.cpp)
