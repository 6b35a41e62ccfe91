# The paper's Scanline Z-buffer ray caster (section 2).
tetscan_folder_library(tetscan_render)
target_link_libraries(tetscan_render ${tetscan_render_SCOPE} tetscan_scene tetscan_mesh)
# Bit-identical results for every region split (SPEC section 5): no contraction of a*b+c into FMAs that
# could differ between inlining contexts.
target_compile_options(tetscan_render PRIVATE -ffp-contract=off)
