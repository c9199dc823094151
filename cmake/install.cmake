# Installation (make install PREFIX=..., cmake --install), the CMake package (find_package(t4t)),
# the Debian package (cpack -G DEB) and the tests that use them. Included by CMakeLists.txt.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# installing (and cpack's preinstall step) builds nothing first: not the test programs (make install
# builds the tool itself first)
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

# The data files an installed t4t finds beside its binary (<bin>/../share/t4t, t4t/core/paths.h).
set(T4T_INSTALL_DATA_DIR ${CMAKE_INSTALL_DATADIR}/t4t)
install(TARGETS t4t_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(FILES ${CMAKE_SOURCE_DIR}/models/demo/t4t_demo.pth ${CMAKE_SOURCE_DIR}/models/demo/size.txt
              ${CMAKE_SOURCE_DIR}/models/demo/model.txt
        DESTINATION ${T4T_INSTALL_DATA_DIR}/models/demo COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/configs DESTINATION ${T4T_INSTALL_DATA_DIR} COMPONENT runtime)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/web/assist DESTINATION ${T4T_INSTALL_DATA_DIR}/web COMPONENT runtime)
# the wearer's voice enrollment (its prompts are configs/voice_enroll.txt, beside it as in the tree)
install(PROGRAMS ${CMAKE_SOURCE_DIR}/scripts/voice_enroll.sh DESTINATION ${T4T_INSTALL_DATA_DIR}/scripts COMPONENT runtime)
set(T4T_LABEL_MAPS ${CMAKE_SOURCE_DIR}/../shared/data/stanford2d3d)
if(EXISTS ${T4T_LABEL_MAPS}/semantic_labels.json)
  install(FILES ${T4T_LABEL_MAPS}/semantic_labels.json ${T4T_LABEL_MAPS}/name2label.json
          DESTINATION ${T4T_INSTALL_DATA_DIR}/data/stanford2d3d COMPONENT runtime)
else()
  message(WARNING "no Stanford2D3D label maps in ${T4T_LABEL_MAPS}: an installed t4t cannot read Stanford2D3D")
endif()

# The C++ API: headers, the static libraries and the package files.
install(TARGETS t4t_base t4t EXPORT t4tTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/t4t DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT dev)
set(T4T_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/t4t)
install(EXPORT t4tTargets NAMESPACE t4t:: DESTINATION ${T4T_CMAKE_DIR} COMPONENT dev)
# the ONNX export links Debian's libonnx (CMakeLists.txt): the package then finds it as well
if(TARGET onnx)
  set(T4T_PACKAGE_ONNX 1)
else()
  set(T4T_PACKAGE_ONNX 0)
endif()
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/t4tConfig.cmake.in ${CMAKE_BINARY_DIR}/t4tConfig.cmake
                              INSTALL_DESTINATION ${T4T_CMAKE_DIR} PATH_VARS T4T_INSTALL_DATA_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/t4tConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/t4tConfig.cmake ${CMAKE_BINARY_DIR}/t4tConfigVersion.cmake
        DESTINATION ${T4T_CMAKE_DIR} COMPONENT dev)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/t4t/examples COMPONENT dev)

# cpack -G DEB (in the build folder): one package, t4t, for /usr. Its Depends are the Debian packages
# of the shared libraries the binary links (dpkg-shlibdeps); what a C++ program built on the
# package needs besides is in Suggests.
set(CPACK_PACKAGE_NAME t4t)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Trans4Trans in C++: transparent-object segmentation and navigation assistance")
set(CPACK_PACKAGE_DESCRIPTION "The t4t tool (segment, assist, train, eval, bench, sim-bench), the shipped demo model, the
 assistance settings and the phone page, and the C++ API (headers, static libraries, find_package(t4t)).")
set(CPACK_PACKAGE_CONTACT "t4t maintainers <t4t@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libopenblas0-openmp")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "espeak-ng-data, pocketsphinx-en-us")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "sphinxtrain, pocketsphinx, sphinxbase-utils, libtorch-dev, libopencv-dev, libyaml-cpp-dev, nlohmann-json3-dev, libfmt-dev, libspdlog-dev, libpng-dev, cmake")
set(CPACK_GENERATOR DEB)
include(CPack)

if(T4T_TESTS)
  # install into a temporary prefix and run the installed t4t away from the source tree; build the
  # example against the installed package; build the .deb and run what it holds.
  foreach(t install_run install_example install_deb)
    add_test(NAME ${t} COMMAND bash ${CMAKE_SOURCE_DIR}/tests/install/${t}.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
    set_tests_properties(${t} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
endif()
