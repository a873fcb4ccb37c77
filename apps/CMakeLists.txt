# The objrecon command-line tool: a thin layer over the libraries.
find_package(CLI11 REQUIRED)
add_executable(objrecon
  main.cpp
  segmenters.cpp
  cmd_run.cpp
  cmd_batch.cpp
  cmd_eval.cpp
  cmd_gt_depth.cpp
  cmd_synth.cpp
  cmd_render.cpp
  cmd_view.cpp
  cmd_record.cpp
)
target_link_libraries(objrecon PRIVATE objrecon::pipeline objrecon::eval objrecon::synth objrecon::io objrecon::segment
                      CLI11::CLI11 objrecon_warnings)
target_link_libraries(objrecon PRIVATE objrecon::viz objrecon::io_live)
# --segmenter yolact: the DNN segmenter; the shipped model is looked up in the source tree too.
target_link_libraries(objrecon PRIVATE objrecon::segment_dnn objrecon_opencv_dnn)
# --depth learned: learned VJTR (objrecon::vjtr_dnn).
target_link_libraries(objrecon PRIVATE objrecon::vjtr_dnn)
target_compile_definitions(objrecon PRIVATE OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

install(TARGETS objrecon RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The shipped YOLACT++ model, where shipped_model_candidates() looks next to an installed bin/.
install(FILES ${PROJECT_SOURCE_DIR}/models/yolact-ycbv-r18l.yolact ${PROJECT_SOURCE_DIR}/models/vjtr-ycbv-r18.vjtr
        DESTINATION ${OBJRECON_INSTALL_MODELSDIR})
