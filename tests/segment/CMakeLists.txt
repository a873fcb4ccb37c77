# tests for segment
objrecon_add_test(test_segment_ground_truth SOURCES test_ground_truth.cpp LIBS objrecon::segment objrecon::io)
objrecon_add_test(test_segment_plane SOURCES test_plane.cpp LIBS objrecon::segment)
objrecon_add_test(test_segment_geometric SOURCES test_geometric.cpp LIBS objrecon::segment)
objrecon_add_test(test_segment_geometric_ycbv SOURCES test_geometric_ycbv.cpp
                  LIBS objrecon::segment objrecon::io objrecon::eval)
objrecon_add_test(test_segment_supports SOURCES test_supports.cpp LIBS objrecon::segment)
objrecon_add_test(test_segment_tum_frame SOURCES test_tum_frame.cpp LIBS objrecon::segment objrecon::io)
objrecon_add_test(test_segment_workspace SOURCES test_workspace.cpp LIBS objrecon::segment objrecon::io)
