cmake_minimum_required(VERSION 3.18)
project(trans4trans_cpp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Executables reuse the library's precompiled header only with the same flags: build them with
# -fPIC as well (instead of CMake's -fPIE), which Debian's default-PIE linking accepts.
function(t4t_reuse_pch target)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
  target_compile_options(${target} PRIVATE -fPIC)
  target_precompile_headers(${target} REUSE_FROM t4t)
endfunction()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(T4T_WITH_TORCH "Build the torch-based parts: model, checkpoints, training, the t4t tool" ON)
option(T4T_TESTS "Build the tests" ON)
option(T4T_BENCH "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  # precompiled headers and ccache only work together with this sloppiness
  set(ENV{CCACHE_SLOPPINESS} "pch_defines,time_macros,include_file_mtime,include_file_ctime")
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui photo)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PNG REQUIRED)

# ---------------------------------------------------------------------------
# t4t_base: everything that needs no tensor engine (data, metrics, assistance, simulator).
# It compiles fast, and the assistance system can run on it with any segmenter.
set(T4T_BASE_DIRS core data eval assist sim)
# t4t: the torch-based parts (model, checkpoint, kernels, training, runtime).
set(T4T_TORCH_DIRS model checkpoint kernels train runtime export)

set(T4T_BASE_SOURCES)
foreach(d ${T4T_BASE_DIRS})
  file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${d}/*.cpp)
  list(APPEND T4T_BASE_SOURCES ${_s})
endforeach()

add_library(t4t_base STATIC ${T4T_BASE_SOURCES})
target_include_directories(t4t_base PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                           PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(t4t_base PUBLIC ${OpenCV_LIBS} yaml-cpp nlohmann_json::nlohmann_json
                      fmt::fmt spdlog::spdlog Threads::Threads PNG::PNG)
# the source tree's paths: for this build and its tests only, not for an installed package's users
target_compile_definitions(t4t_base PUBLIC $<BUILD_INTERFACE:T4T_SOURCE_DIR="${CMAKE_SOURCE_DIR}">
                           $<BUILD_INTERFACE:T4T_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared">)
target_compile_options(t4t_base PRIVATE -Wall -Wextra -Wno-unused-parameter)
include(cmake/voice_pronunciations.cmake)
target_include_directories(t4t_base PRIVATE ${T4T_GENERATED_DIR})

# espeak-ng for speech (library); optional at build time, the command-line program is the fallback
find_library(ESPEAK_NG_LIB espeak-ng)
find_path(ESPEAK_NG_INCLUDE espeak-ng/speak_lib.h)
if(ESPEAK_NG_LIB AND ESPEAK_NG_INCLUDE)
  target_compile_definitions(t4t_base PUBLIC T4T_HAVE_ESPEAK_NG=1)
  target_include_directories(t4t_base PRIVATE ${ESPEAK_NG_INCLUDE})
  target_link_libraries(t4t_base PUBLIC ${ESPEAK_NG_LIB})
endif()

# pocketsphinx for voice commands (offline, a fixed grammar); optional: without it the voice input
# says what to install
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(POCKETSPHINX QUIET pocketsphinx sphinxbase)
endif()
if(POCKETSPHINX_FOUND)
  target_compile_definitions(t4t_base PUBLIC T4T_HAVE_POCKETSPHINX=1)
  target_include_directories(t4t_base PRIVATE ${POCKETSPHINX_INCLUDE_DIRS})
  target_link_libraries(t4t_base PUBLIC ${POCKETSPHINX_LINK_LIBRARIES})
  message(STATUS "pocketsphinx: ${POCKETSPHINX_LINK_LIBRARIES}")
else()
  message(WARNING "libpocketsphinx-dev is not installed: no voice commands")
endif()

# cpp-httplib (libcpp-httplib-dev) for `t4t assist --serve`, the phone page; optional: without it
# --serve says what to install. Debian builds it as a shared library with TLS/zlib/brotli switched
# on: its pkg-config flags are part of its ABI, so they are used wherever httplib.h is included.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(HTTPLIB QUIET cpp-httplib)
endif()
if(HTTPLIB_FOUND)
  # only the server's file includes httplib.h (web_server_available() tells the others)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/assist/web/server.cpp PROPERTIES
                              COMPILE_DEFINITIONS T4T_HAVE_HTTPLIB=1 COMPILE_OPTIONS "${HTTPLIB_CFLAGS_OTHER}")
  target_link_libraries(t4t_base PUBLIC ${HTTPLIB_LINK_LIBRARIES})
  message(STATUS "cpp-httplib ${HTTPLIB_VERSION}: ${HTTPLIB_LINK_LIBRARIES}")
else()
  message(WARNING "libcpp-httplib-dev is not installed: no --serve web page")
endif()

# librealsense2 is optional: a RealSense source is built only when it is found
find_package(realsense2 QUIET)
if(realsense2_FOUND)
  target_compile_definitions(t4t_base PUBLIC T4T_HAVE_REALSENSE=1)
  target_link_libraries(t4t_base PUBLIC realsense2::realsense2)
endif()

if(T4T_WITH_TORCH)
  find_package(Torch REQUIRED)
  find_package(Gloo QUIET)
  set(T4T_TORCH_SOURCES)
  foreach(d ${T4T_TORCH_DIRS})
    file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${d}/*.cpp)
    list(APPEND T4T_TORCH_SOURCES ${_s})
  endforeach()
  add_library(t4t STATIC ${T4T_TORCH_SOURCES})
  target_include_directories(t4t PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
                             PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(t4t PUBLIC t4t_base ${TORCH_LIBRARIES})
  target_compile_options(t4t PRIVATE -Wall -Wno-unused-parameter)
  target_precompile_headers(t4t PRIVATE <torch/torch.h>)
  # c10d's Gloo process group (multi-machine training); its headers come with libgloo-dev
  target_compile_definitions(t4t PRIVATE USE_C10D_GLOO)
  # NCCL for multi-GPU training exists only in CUDA builds of libtorch (Debian's is CPU-only)
  if(TORCH_CUDA_LIBRARIES AND EXISTS ${TORCH_INSTALL_PREFIX}/include/torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp)
    target_compile_definitions(t4t PRIVATE USE_C10D_NCCL)
  endif()
  # ATen's at::parallel_for is a header template: without -fopenmp our own uses of it run on one thread
  find_package(OpenMP REQUIRED)
  target_link_libraries(t4t PUBLIC OpenMP::OpenMP_CXX)
  # The OpenMP build of OpenBLAS shares libtorch's OpenMP threads; the pthread build (the system's
  # default) spins its own threads against them and makes a frame 2-4x slower on 2 cores. DT_RPATH
  # (not RUNPATH) also applies to libtorch's own libblas.so.3 dependency.
  set(T4T_OPENBLAS_OPENMP_DIR /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-openmp)
  if(EXISTS ${T4T_OPENBLAS_OPENMP_DIR}/libblas.so.3)
    target_link_options(t4t INTERFACE "LINKER:--disable-new-dtags" "LINKER:-rpath,${T4T_OPENBLAS_OPENMP_DIR}")
    message(STATUS "BLAS: OpenBLAS (OpenMP) from ${T4T_OPENBLAS_OPENMP_DIR}")
  else()
    message(WARNING "libopenblas0-openmp is not installed: libtorch uses the system BLAS (slower here)")
  endif()
  # oneDNN (libdnnl-dev): the linear layers' matmuls with fused bias/GELU/residual at inference.
  # libtorch already links this library for its convolutions; only the headers are extra.
  find_path(DNNL_INCLUDE oneapi/dnnl/dnnl.hpp)
  find_library(DNNL_LIB dnnl)
  if(DNNL_INCLUDE AND DNNL_LIB)
    # PUBLIC: the executables reuse the library's precompiled header only with the same definitions
    target_compile_definitions(t4t PUBLIC T4T_HAVE_DNNL=1)
    target_include_directories(t4t PRIVATE ${DNNL_INCLUDE})
    target_link_libraries(t4t PUBLIC ${DNNL_LIB})
    message(STATUS "oneDNN: ${DNNL_LIB}")
  else()
    message(WARNING "libdnnl-dev is not installed: linear layers run on the BLAS (slower here)")
  endif()
  find_library(GLOO_LIB gloo)
  if(GLOO_LIB)
    target_link_libraries(t4t PUBLIC ${GLOO_LIB})
  endif()
  # ONNX export (t4t export): Debian's libonnx-dev for the protobuf schema and the checker (libtorch
  # links the same libonnx). Optional: without it `t4t export` says what to install. The libraries
  # are linked by file, not through ONNX's CMake targets, whose definitions (ONNX_ML, ONNX_NAMESPACE)
  # would reach every file of t4t and invalidate the precompiled header the executables share:
  # they go to src/export/onnx.cpp alone.
  find_path(ONNX_INCLUDE onnx/onnx_pb.h)
  find_library(ONNX_LIB onnx)
  find_library(ONNX_PROTO_LIB onnx_proto)
  find_package(Protobuf QUIET)
  if(ONNX_INCLUDE AND ONNX_LIB AND ONNX_PROTO_LIB AND Protobuf_FOUND)
    set_source_files_properties(${CMAKE_SOURCE_DIR}/src/export/onnx.cpp PROPERTIES
                                COMPILE_DEFINITIONS "T4T_HAVE_ONNX=1;ONNX_ML=1;ONNX_NAMESPACE=onnx")
    target_link_libraries(t4t PUBLIC ${ONNX_LIB} ${ONNX_PROTO_LIB} ${Protobuf_LIBRARIES})
    message(STATUS "ONNX: ${ONNX_LIB} (t4t export --format onnx)")
  else()
    message(WARNING "libonnx-dev (or libprotobuf-dev) is not installed: no t4t export --format onnx")
  endif()

  # the command-line tool: one executable, one file per subcommand
  file(GLOB T4T_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/t4t/*.cpp)
  add_executable(t4t_cli ${T4T_TOOL_SOURCES})
  set_target_properties(t4t_cli PROPERTIES OUTPUT_NAME t4t)
  target_link_libraries(t4t_cli PRIVATE t4t CLI11::CLI11)
  t4t_reuse_pch(t4t_cli)
endif()

if(T4T_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  set(T4T_BASE_TEST_SOURCES)
  foreach(d ${T4T_BASE_DIRS})
    file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${d}/*.cpp)
    list(APPEND T4T_BASE_TEST_SOURCES ${_s})
  endforeach()
  add_executable(t4t_base_tests ${T4T_BASE_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/tests/test_main.cpp)
  target_include_directories(t4t_base_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(t4t_base_tests PRIVATE t4t_base GTest::gtest GTest::gmock)
  if(HTTPLIB_FOUND)  # web_test is an httplib client
    set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/assist/web_test.cpp PROPERTIES COMPILE_OPTIONS "${HTTPLIB_CFLAGS_OTHER}")
  endif()
  gtest_discover_tests(t4t_base_tests DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "T4T_BUILD_DIR=${CMAKE_BINARY_DIR}")

  if(T4T_WITH_TORCH)
    set(T4T_TORCH_TEST_SOURCES)
    foreach(d ${T4T_TORCH_DIRS} cli)
      file(GLOB_RECURSE _s CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${d}/*.cpp)
      list(APPEND T4T_TORCH_TEST_SOURCES ${_s})
    endforeach()
    add_executable(t4t_tests ${T4T_TORCH_TEST_SOURCES} ${CMAKE_SOURCE_DIR}/tests/test_main.cpp)
    target_include_directories(t4t_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(t4t_tests PRIVATE t4t GTest::gtest GTest::gmock)
    t4t_reuse_pch(t4t_tests)
    add_dependencies(t4t_tests t4t_cli)
    gtest_discover_tests(t4t_tests DISCOVERY_TIMEOUT 120
                         PROPERTIES ENVIRONMENT "T4T_BUILD_DIR=${CMAKE_BINARY_DIR};OMP_NUM_THREADS=1")
    # the phone page of `t4t assist --serve` in headless Chromium (tests/web; exit 77: skipped, no
    # chromium or puppeteer-core); alone, as it measures delays; its screenshot goes to the build folder
    find_program(NODE_PROGRAM node)
    if(NODE_PROGRAM AND HTTPLIB_FOUND)
      add_test(NAME web_browser COMMAND ${NODE_PROGRAM} ${CMAKE_SOURCE_DIR}/tests/web/browser_test.mjs ${CMAKE_BINARY_DIR})
      set_tests_properties(web_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE
                           ENVIRONMENT "T4T_WEB_SCREENSHOT=${CMAKE_BINARY_DIR}/web_page.png")
    endif()
  endif()
endif()

if(T4T_BENCH AND T4T_WITH_TORCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB T4T_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
    if(T4T_BENCH_SOURCES)
      add_executable(t4t_bench ${T4T_BENCH_SOURCES})
      target_link_libraries(t4t_bench PRIVATE t4t benchmark::benchmark)
      t4t_reuse_pch(t4t_bench)
    endif()
  endif()
endif()

# The fuzz target is its own project: fuzz/CMakeLists.txt (make fuzz).

# make install PREFIX=..., find_package(t4t), cpack -G DEB, and their tests
if(T4T_WITH_TORCH)
  include(${CMAKE_SOURCE_DIR}/cmake/install.cmake)
endif()
