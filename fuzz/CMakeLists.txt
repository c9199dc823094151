# The fuzz build is its own small project (clang, sanitizers), so the main build stays gcc.
cmake_minimum_required(VERSION 3.18)
project(t4t_fuzz CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Torch REQUIRED)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(READER_SOURCES ${ROOT}/src/checkpoint/pickle.cpp ${ROOT}/src/checkpoint/checkpoint.cpp ${ROOT}/src/core/fs.cpp)

add_executable(checkpoint_fuzz ${ROOT}/fuzz/checkpoint_fuzz.cpp ${READER_SOURCES})
target_include_directories(checkpoint_fuzz PRIVATE ${ROOT}/include)
target_compile_options(checkpoint_fuzz PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(checkpoint_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(checkpoint_fuzz PRIVATE ${TORCH_LIBRARIES})

add_executable(make_seeds ${ROOT}/fuzz/make_seeds.cpp ${READER_SOURCES})
target_include_directories(make_seeds PRIVATE ${ROOT}/include)
target_link_libraries(make_seeds PRIVATE ${TORCH_LIBRARIES})
