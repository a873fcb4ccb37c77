# objrecon::segment_dnn: YOLACT++ instance segmentation through OpenCV DNN (ONNX). Sits above
# objrecon::segment. The pure post-processing files (priors, boxes, fast_nms, masks,
# deform_conv, model_file) use Eigen and the standard library only (model_file: nlohmann-json).
find_package(nlohmann_json 3 REQUIRED)

# OpenCV core, imgproc and dnn. Debian 12's component -dev packages (libopencv-dnn-dev) ship no
# OpenCVConfig.cmake (only libopencv-dev does): use it when present, else the headers and libraries.
add_library(objrecon_opencv_dnn INTERFACE)
# Private helpers of the OpenCV DNN stages (src/opencv_dnn), for the build only.
target_include_directories(objrecon_opencv_dnn INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src/opencv_dnn>)
find_package(OpenCV 4 QUIET COMPONENTS core imgproc dnn)
if(OpenCV_FOUND)
  target_include_directories(objrecon_opencv_dnn SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(objrecon_opencv_dnn INTERFACE opencv_core opencv_imgproc opencv_dnn)
else()
  find_path(OBJRECON_OPENCV_DNN_INCLUDE_DIR NAMES opencv2/dnn.hpp PATH_SUFFIXES opencv4 REQUIRED)
  target_include_directories(objrecon_opencv_dnn SYSTEM INTERFACE ${OBJRECON_OPENCV_DNN_INCLUDE_DIR})
  foreach(c dnn imgproc core)
    find_library(OBJRECON_OPENCV_DNN_${c}_LIBRARY NAMES opencv_${c} REQUIRED)
    target_link_libraries(objrecon_opencv_dnn INTERFACE ${OBJRECON_OPENCV_DNN_${c}_LIBRARY})
  endforeach()
endif()

add_library(objrecon_segment_dnn
  priors.cpp
  boxes.cpp
  fast_nms.cpp
  masks.cpp
  deform_conv.cpp
  gemm.cpp
  model_file.cpp
  preprocess.cpp
  dnn_layers.cpp
  yolact.cpp
)
add_library(objrecon::segment_dnn ALIAS objrecon_segment_dnn)
# The DCN GEMM also in an AVX2 + FMA build, chosen at run time (gemm.hpp).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(objrecon_segment_dnn PRIVATE gemm_avx2.cpp)
  set_source_files_properties(gemm_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  target_compile_definitions(objrecon_segment_dnn PRIVATE OBJRECON_HAVE_AVX2_GEMM)
endif()
target_include_directories(objrecon_segment_dnn PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_segment_dnn
  PUBLIC objrecon::segment objrecon::core
  PRIVATE objrecon_opencv_dnn nlohmann_json::nlohmann_json objrecon_warnings)
objrecon_install_library(objrecon_segment_dnn segment_dnn)
