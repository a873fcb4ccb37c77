objrecon_add_test(test_accuracy SOURCES test_accuracy.cpp LIBS objrecon::pipeline objrecon::eval)
