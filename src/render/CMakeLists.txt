# The paper's Scanline Z-buffer ray caster (section 2).
tetscan_folder_library(tetscan_render)
target_link_libraries(tetscan_render ${tetscan_render_SCOPE} tetscan_scene tetscan_mesh)
