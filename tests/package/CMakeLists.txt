# Tests of the installed package and of dataset-scale runs (they drive the objrecon tool).
find_program(OBJRECON_JQ jq REQUIRED)

set(objrecon_data "${PROJECT_SOURCE_DIR}/../shared/data")
if(DEFINED ENV{OBJRECON_DATA_DIR})
  set(objrecon_data "$ENV{OBJRECON_DATA_DIR}")
endif()
# Needs the whole build (cmake --install); scripts/test builds everything first. In a sanitizer
# build (OBJRECON_SANITIZE) the consumer is compiled with the same sanitizer flags.
add_test(NAME package_consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DSCENE=${objrecon_data}/ycbv/0001 -DMIN_OBJECTS=3
                 "-DCXX_FLAGS=${OBJRECON_SANITIZE_CXX_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer.cmake)
set_tests_properties(package_consumer PROPERTIES SKIP_REGULAR_EXPRESSION "SKIP: shared data missing" TIMEOUT 900)

add_test(NAME batch_shards COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shards.sh $<TARGET_FILE:objrecon>
                                   ${CMAKE_CURRENT_BINARY_DIR}/shards)
set_tests_properties(batch_shards PROPERTIES TIMEOUT 600)
