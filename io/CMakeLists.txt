# shoal::io — generic file formats at the edges: text files and the data search path, IDX and
# the MNIST set, PNG, SVG plots, a bitmap font (each env parses its own map files in its home).
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
add_library(shoal_io bitmap_font.cpp idx.cpp mnist_files.cpp png.cpp
  svg_plot.cpp text_file.cpp)
add_library(shoal::io ALIAS shoal_io)
set_target_properties(shoal_io PROPERTIES EXPORT_NAME io)
target_link_libraries(shoal_io PUBLIC shoal_core
  PRIVATE PNG::PNG ZLIB::ZLIB nlohmann_json::nlohmann_json shoal_options)
target_compile_definitions(shoal_io PRIVATE
  SHOAL_SOURCE_MAPS_DIR="${SHOAL_SOURCE_MAPS_DIR}"
  SHOAL_INSTALL_MAPS_DIR="${SHOAL_INSTALL_MAPS_DIR}"
  SHOAL_SOURCE_MNIST_DIR="${SHOAL_SOURCE_MNIST_DIR}"
  SHOAL_INSTALL_MNIST_DIR="${SHOAL_INSTALL_MNIST_DIR}")
install(TARGETS shoal_io EXPORT shoalTargets)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/io FILES_MATCHING PATTERN "*.h")
