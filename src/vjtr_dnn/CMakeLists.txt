# objrecon::vjtr_dnn: learned VJTR (Sec. 2.3.2, Eq. (8)-(9) with K learned). Builds each
# instance's crop, runs the residual network of training/objrecon_vjtr through OpenCV DNN (ONNX),
# batched over a frame's instances, and hands depth + confidence to core's VJTR as a
# DepthEstimator. Sits above objrecon::core; crop and model_file use Eigen / the standard
# library only (model_file: nlohmann-json), learned_depth uses OpenCV DNN.
find_package(nlohmann_json 3 REQUIRED)
add_library(objrecon_vjtr_dnn
  crop.cpp
  model_file.cpp
  learned_depth.cpp
)
add_library(objrecon::vjtr_dnn ALIAS objrecon_vjtr_dnn)
target_include_directories(objrecon_vjtr_dnn PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_vjtr_dnn
  PUBLIC objrecon::core
  PRIVATE objrecon_opencv_dnn nlohmann_json::nlohmann_json objrecon_warnings)
objrecon_install_library(objrecon_vjtr_dnn vjtr_dnn)
