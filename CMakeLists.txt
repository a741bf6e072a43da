cmake_minimum_required(VERSION 3.20)
project(lans VERSION 0.2.0 DESCRIPTION "Header-only C++20 RL with asynchronous sensors (LANS)" LANGUAGES CXX)

# Options default ON only when lans is the top-level project (nlohmann/json, mp-units style).
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(LANS_IS_TOP_LEVEL ON)
else()
  set(LANS_IS_TOP_LEVEL OFF)
endif()

option(LANS_BUILD_TESTS "Build the lans unit tests" ${LANS_IS_TOP_LEVEL})
option(LANS_BUILD_EXAMPLES "Build the lans examples" ${LANS_IS_TOP_LEVEL})
option(LANS_BUILD_BENCHMARKS "Build the lans benchmarks (Google Benchmark)" ${LANS_IS_TOP_LEVEL})
option(LANS_BUILD_MUJOCO "Build the asynchronous MuJoCo tasks (needs libmujoco-dev)" ${LANS_IS_TOP_LEVEL})
option(LANS_SANITIZE "Build tests/examples with AddressSanitizer and UBSan" OFF)
option(LANS_INSTALL "Generate the install target" ${LANS_IS_TOP_LEVEL})
# The project's own programs (lans-train, the examples, the benchmarks) are fast by default, as ggml's
# GGML_NATIVE: built for the host CPU and with OpenMP. -DLANS_NATIVE=OFF gives a portable build (or one
# for the -march a user puts in CMAKE_CXX_FLAGS); the INTERFACE target never carries either.
option(LANS_NATIVE "Compile the project's own binaries with -march=native (OFF: portable, or CMAKE_CXX_FLAGS's -march)" ${LANS_IS_TOP_LEVEL})
option(LANS_OPENMP "Build the project's own binaries with OpenMP (the products then use every core)" ${LANS_IS_TOP_LEVEL})
option(LANS_WERROR "Make warnings in the project's own binaries errors (scripts/test.sh, hence CI)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

if(LANS_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The tests train networks; an unoptimised build would be needlessly slow.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

add_library(lans INTERFACE)
add_library(lans::lans ALIAS lans)
target_compile_features(lans INTERFACE cxx_std_20)
target_include_directories(lans INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lans INTERFACE Eigen3::Eigen)

if(LANS_INSTALL)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  # Re-evaluate the include dir now that GNUInstallDirs is known.
  set_property(TARGET lans PROPERTY INTERFACE_INCLUDE_DIRECTORIES
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(DIRECTORY include/lans DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS lans EXPORT lansTargets)
  set(LANS_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/lans)
  install(EXPORT lansTargets NAMESPACE lans:: DESTINATION ${LANS_CMAKE_DIR})
  configure_package_config_file(cmake/lansConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/lansConfig.cmake INSTALL_DESTINATION ${LANS_CMAKE_DIR})
  # Header-only: the version file must not pin an architecture.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/lansConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/lansConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/lansConfigVersion.cmake
          DESTINATION ${LANS_CMAKE_DIR})
endif()

# Flags for the project's own binaries only; the INTERFACE target stays clean.
if(LANS_IS_TOP_LEVEL)
  add_library(lans_dev_flags INTERFACE)
  target_compile_options(lans_dev_flags INTERFACE -Wall -Wextra -Wpedantic)
  if(LANS_WERROR)
    target_compile_options(lans_dev_flags INTERFACE -Werror)
  endif()
  if(LANS_NATIVE AND CMAKE_CXX_FLAGS MATCHES "-march=")
    # A later -march=native would silently override the user's target.
    message(STATUS "lans: CMAKE_CXX_FLAGS sets -march; LANS_NATIVE adds no -march=native")
  elseif(LANS_NATIVE)
    target_compile_options(lans_dev_flags INTERFACE -march=native)
  endif()
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    include(CheckCXXSourceCompiles)
    unset(LANS_TARGET_AVX512 CACHE)
    set(CMAKE_REQUIRED_FLAGS "${CMAKE_CXX_FLAGS}")
    if(LANS_NATIVE AND NOT CMAKE_CXX_FLAGS MATCHES "-march=")
      string(APPEND CMAKE_REQUIRED_FLAGS " -march=native")
    endif()
    check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}" LANS_TARGET_AVX512)
    unset(CMAKE_REQUIRED_FLAGS)
    if(LANS_TARGET_AVX512)
      # GCC 12's own avx512fintrin.h trips -Wmaybe-uninitialized and -Wuninitialized
      # (`__m512 __Y = __Y;` in _mm512_undefined_*, GCC PR 105593); builds without AVX-512 keep both.
      target_compile_options(lans_dev_flags INTERFACE -Wno-maybe-uninitialized -Wno-uninitialized)
    endif()
  endif()
  if(LANS_OPENMP)
    find_package(OpenMP REQUIRED)
    target_link_libraries(lans_dev_flags INTERFACE OpenMP::OpenMP_CXX)
  endif()
  if(LANS_SANITIZE)
    target_compile_options(lans_dev_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                    -fno-sanitize-recover=all)
    target_link_options(lans_dev_flags INTERFACE -fsanitize=address,undefined)
  endif()
endif()

if(LANS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LANS_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(LANS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
