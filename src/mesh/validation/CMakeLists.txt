# The only target that uses CGAL (exact predicates for validation).
find_package(CGAL REQUIRED)
tetscan_folder_library(tetscan_validation)
target_link_libraries(tetscan_validation ${tetscan_validation_SCOPE} tetscan_mesh)
if(tetscan_validation_SCOPE STREQUAL "PUBLIC")
  target_link_libraries(tetscan_validation PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json)
endif()
