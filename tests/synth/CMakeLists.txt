# tests for synth
objrecon_add_test(test_synth_rng SOURCES test_synth_rng.cpp LIBS objrecon::synth)
objrecon_add_test(test_synth_shapes SOURCES test_synth_shapes.cpp LIBS objrecon::synth)
objrecon_add_test(test_synth_structured_light SOURCES test_synth_structured_light.cpp LIBS objrecon::synth)
objrecon_add_test(test_synth_tof SOURCES test_synth_tof.cpp LIBS objrecon::synth)
objrecon_add_test(test_synth_scene SOURCES test_synth_scene.cpp LIBS objrecon::synth objrecon::eval objrecon::io)
objrecon_add_test(test_synth_output SOURCES test_synth_output.cpp LIBS objrecon::synth objrecon::io)
objrecon_add_test(test_synth_pipeline SOURCES test_synth_pipeline.cpp
                  LIBS objrecon::synth objrecon::pipeline objrecon::segment objrecon::eval objrecon::io)
# The command layer (apps/cmd_synth.cpp) is compiled into its test directly.
objrecon_add_test(test_synth_cli SOURCES test_synth_cli.cpp ${PROJECT_SOURCE_DIR}/apps/cmd_synth.cpp
                  LIBS objrecon::synth objrecon::io)
target_include_directories(test_synth_cli PRIVATE ${PROJECT_SOURCE_DIR}/apps)
objrecon_add_test(test_synth_textured SOURCES test_synth_textured.cpp LIBS objrecon::synth)
objrecon_add_test(test_synth_train SOURCES test_synth_train.cpp LIBS objrecon::synth objrecon::io)
objrecon_add_test(test_synth_office SOURCES test_synth_office.cpp LIBS objrecon::synth objrecon::segment)
