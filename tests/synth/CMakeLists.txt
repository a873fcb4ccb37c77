# tests for synth
objrecon_add_test(test_synth_rng SOURCES test_synth_rng.cpp LIBS objrecon::synth)
