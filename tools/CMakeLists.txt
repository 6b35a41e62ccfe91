# Benchmark drivers (programs that print JSON; never timed assertions in tests).
add_executable(bench_integrators bench_integrators.cpp)
target_link_libraries(bench_integrators PRIVATE tetscan_scene)
add_executable(bench_face_table bench_face_table.cpp)
target_link_libraries(bench_face_table PRIVATE tetscan_mesh tetscan_core)

# generate_default_scene: CGAL Mesh_3 on an implicit domain -> data/default-scene.vtk (docs/default-scene.md).
# Tools may link heavy dependencies directly.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  add_executable(generate_default_scene generate_default_scene.cpp)
  target_link_libraries(generate_default_scene PRIVATE tetscan_mesh tetscan_core CGAL::CGAL)
endif()

# make_golden_mesh: a generated golden scene's mesh from its manifest spec (docs/golden.md). golden_test runs it
# from the build folder of the tetscan it tests, so building tetscan builds it too.
add_executable(make_golden_mesh make_golden_mesh.cpp)
target_link_libraries(make_golden_mesh PRIVATE tetscan_mesh tetscan_core nlohmann_json::nlohmann_json)
add_dependencies(tetscan make_golden_mesh)

# bench_frame: the render phase of one frame repeated in one process (docs/performance.md).
add_executable(bench_frame bench_frame.cpp)
target_link_libraries(bench_frame PRIVATE tetscan_render tetscan_scene tetscan_validation tetscan_mesh tetscan_core)

# bench_first_touch: the cost of fresh pages, 4 KiB against transparent huge pages (docs/performance.md).
add_executable(bench_first_touch bench_first_touch.cpp)
