# Camera, transfer function and the production integrators.
tetscan_folder_library(tetscan_scene)
target_link_libraries(tetscan_scene ${tetscan_scene_SCOPE} tetscan_mesh nlohmann_json::nlohmann_json)
# The block kernel's AVX-512 functions have FMA in their target: no contraction of a*b+c, so that they give the
# bits of the AVX2 and baseline versions (which have no FMA). The kernel's lane templates pass 64-byte vectors only
# between always-inline functions, so GCC's note on their calling convention does not apply.
target_compile_options(tetscan_scene PRIVATE -ffp-contract=off $<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>)
