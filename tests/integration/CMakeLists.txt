objrecon_add_test(test_accuracy SOURCES test_accuracy.cpp LIBS objrecon::pipeline objrecon::eval)
objrecon_add_test(test_yolact_ycbv SOURCES test_yolact_ycbv.cpp
                  LIBS objrecon::pipeline objrecon::eval objrecon::segment_dnn)
