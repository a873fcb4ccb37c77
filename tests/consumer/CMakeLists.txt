# A program outside the objrecon tree that uses the installed package (tests/package/consumer.cmake
# configures it against a `cmake --install` prefix).
cmake_minimum_required(VERSION 3.20)
project(objrecon_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(objrecon 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE objrecon::pipeline)
