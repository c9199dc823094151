# A program of your own on the installed t4t: configure it with the prefix t4t was installed to,
#   cmake -S examples/segment_and_decide -B build-example -DCMAKE_PREFIX_PATH=/usr/local
#   cmake --build build-example && build-example/segment_and_decide CHECKPOINT.pth IMAGE [DEPTH.png]
cmake_minimum_required(VERSION 3.18)
project(segment_and_decide LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(t4t REQUIRED)
add_executable(segment_and_decide main.cpp)
target_link_libraries(segment_and_decide PRIVATE t4t::t4t)
