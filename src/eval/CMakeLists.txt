# objrecon::eval: metrics against posed meshes. Sits above core and io.
add_library(objrecon_eval
  metrics.cpp
)
add_library(objrecon::eval ALIAS objrecon_eval)
target_include_directories(objrecon_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(objrecon_eval PUBLIC objrecon::core objrecon::io PRIVATE objrecon_warnings)
