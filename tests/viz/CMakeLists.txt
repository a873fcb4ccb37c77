# tests for viz. The golden image is rendered with OSMesa (software, no display needed).
objrecon_add_test(test_viz_render SOURCES test_render.cpp LIBS objrecon::viz objrecon::io)
target_compile_definitions(test_viz_render PRIVATE OBJRECON_VIZ_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
objrecon_add_test(test_viz_live SOURCES test_live.cpp LIBS objrecon::viz objrecon::io_live)
objrecon_add_test(test_viz_record SOURCES test_record.cpp ${PROJECT_SOURCE_DIR}/apps/cmd_record.cpp
                  LIBS objrecon::io_live)
target_include_directories(test_viz_record PRIVATE ${PROJECT_SOURCE_DIR}/apps)
# The real window under Xvfb (skipped without xvfb-run).
if(TARGET objrecon)
  add_test(NAME viz_view_xvfb_smoke
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/view_smoke.sh $<TARGET_FILE:objrecon> ${PROJECT_SOURCE_DIR}/../shared/data)
  set_tests_properties(viz_view_xvfb_smoke PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
  # ASan builds: the viewer runs with keep_dri_loaded preloaded (why: keep_dri_loaded.cpp).
  if(OBJRECON_SANITIZE MATCHES "address")
    add_library(objrecon_test_keep_dri_loaded MODULE keep_dri_loaded.cpp)
    target_link_libraries(objrecon_test_keep_dri_loaded PRIVATE ${CMAKE_DL_LIBS})
    set_tests_properties(viz_view_xvfb_smoke PROPERTIES ENVIRONMENT
      "OBJRECON_VIEW_PRELOAD=${OBJRECON_SANITIZE_PRELOAD}:$<TARGET_FILE:objrecon_test_keep_dri_loaded>")
  endif()
endif()
objrecon_add_test(test_viz_fused SOURCES test_fused_render.cpp LIBS objrecon::viz objrecon::io)
