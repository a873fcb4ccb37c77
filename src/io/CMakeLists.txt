# objrecon::io: frame sources and writers. Sits above core.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(nlohmann_json 3 REQUIRED)
find_library(MATIO_LIBRARY NAMES matio REQUIRED)
find_path(MATIO_INCLUDE_DIR NAMES matio.h REQUIRED)

add_library(objrecon_io
  formats.cpp
)
add_library(objrecon::io ALIAS objrecon_io)
target_include_directories(objrecon_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${MATIO_INCLUDE_DIR})
target_link_libraries(objrecon_io PUBLIC objrecon::core PRIVATE ${OpenCV_LIBS} ${MATIO_LIBRARY}
                      nlohmann_json::nlohmann_json objrecon_warnings)
