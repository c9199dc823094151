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

# ---------------------------------------------------------------------------------------------------
# The other readers of outside input: the engine-free library (core, data, assist) built again with
# the sanitizers and coverage, and one target per reader.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui photo)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED cpp-httplib)
set(SAN -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined)
set(BASE_SOURCES)
foreach(d core data eval assist)
  file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${ROOT}/src/${d}/*.cpp)
  list(APPEND BASE_SOURCES ${_s})
endforeach()
add_library(t4t_base_fuzz STATIC ${BASE_SOURCES})
target_include_directories(t4t_base_fuzz PUBLIC ${ROOT}/include PRIVATE ${ROOT}/src)
include(${ROOT}/cmake/voice_pronunciations.cmake)
target_include_directories(t4t_base_fuzz PRIVATE ${T4T_GENERATED_DIR})
target_compile_options(t4t_base_fuzz PRIVATE ${SAN} -fsanitize=fuzzer-no-link)
target_compile_definitions(t4t_base_fuzz PUBLIC T4T_SOURCE_DIR="${ROOT}" T4T_SHARED_DIR="${ROOT}/../shared")
set_source_files_properties(${ROOT}/src/assist/web/server.cpp PROPERTIES
                            COMPILE_DEFINITIONS T4T_HAVE_HTTPLIB=1 COMPILE_OPTIONS "${HTTPLIB_CFLAGS_OTHER}")
target_link_libraries(t4t_base_fuzz PUBLIC ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json fmt::fmt
                      spdlog::spdlog Threads::Threads PNG::PNG ${HTTPLIB_LINK_LIBRARIES})

# pocketsphinx (not instrumented) for the voice input, as in the main build
pkg_check_modules(POCKETSPHINX QUIET pocketsphinx sphinxbase)
if(POCKETSPHINX_FOUND)
  set_source_files_properties(${ROOT}/src/assist/control/voice.cpp ${ROOT}/src/assist/control/sphinx.cpp
                              PROPERTIES COMPILE_DEFINITIONS T4T_HAVE_POCKETSPHINX=1)
  target_include_directories(t4t_base_fuzz PRIVATE ${POCKETSPHINX_INCLUDE_DIRS})
  target_link_libraries(t4t_base_fuzz PUBLIC ${POCKETSPHINX_LINK_LIBRARIES})
else()
  message(WARNING "libpocketsphinx-dev is not installed: voice_fuzz reads nothing")
endif()

set(INPUT_FUZZERS config_fuzz settings_fuzz sources_fuzz image_fuzz control_fuzz stanford_fuzz web_fuzz voice_fuzz)
foreach(t ${INPUT_FUZZERS})
  add_executable(${t} ${ROOT}/fuzz/${t}.cpp)
  target_compile_options(${t} PRIVATE ${SAN} -fsanitize=fuzzer)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${t} PRIVATE t4t_base_fuzz)
endforeach()
set_source_files_properties(${ROOT}/fuzz/web_fuzz.cpp PROPERTIES COMPILE_OPTIONS "${HTTPLIB_CFLAGS_OTHER}")

# the starting corpus of those targets (images of odd sizes and bit depths are written, not stored)
add_executable(make_input_seeds ${ROOT}/fuzz/make_input_seeds.cpp)
target_link_libraries(make_input_seeds PRIVATE ${OpenCV_LIBS})
