cmake_minimum_required(VERSION 3.25)
project(hrc VERSION 0.1.0 DESCRIPTION "Human-robot collaboration: goal inference and task allocation" LANGUAGES CXX)

# Tests, apps and benchmarks are for hrc's own developers: off when hrc is a subproject.
set(hrc_top_level OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(hrc_top_level ON)
endif()
option(HRC_WITH_GLPK "Build the GLPK MILP allocator (hrc::glpk)" ON)
option(HRC_BUILD_TESTS "Build hrc's tests" ${hrc_top_level})
option(HRC_BUILD_APPS "Build the hrc command-line tool" ${hrc_top_level})
option(HRC_BUILD_BENCHMARKS "Build hrc_bench (Google Benchmark)" ${hrc_top_level})
option(HRC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(HRC_FUZZ "Build the libFuzzer harnesses (clang; scripts/fuzz)" OFF)
option(HRC_PYTHON "Build the Python module hrc (pybind11; docs/python.md)" OFF)

if(hrc_top_level AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Private warnings and sanitizer flags: never global, never exported.
add_library(hrc_warnings INTERFACE)
target_compile_options(hrc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)
if(HRC_SANITIZE)
  target_compile_options(hrc_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(hrc_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(HRC_FUZZ)
  # Coverage instrumentation for libFuzzer in hrc itself, plus the sanitizers
  # that turn silent memory errors and undefined behaviour into crashes.
  target_compile_options(hrc_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                                                -fno-sanitize-recover=undefined)
  target_link_options(hrc_warnings INTERFACE -fsanitize=address,undefined)
endif()

# hrc::hrc, the core (Eigen and the standard library only), precompiled. The
# same headers work header-only (include <hrc/hrc.hpp>, build nothing): here
# src/core/X.cpp compiles include/hrc/impl/X_inl.hpp once, and HRC_COMPILED
# (PUBLIC) turns the headers' definitions into declarations for every user
# (include/hrc/config.hpp). Hot paths stay inline in the headers either way.
file(GLOB hrc_core_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(hrc ${hrc_core_sources})
add_library(hrc::hrc ALIAS hrc)
target_compile_features(hrc PUBLIC cxx_std_20)
target_compile_definitions(hrc PUBLIC HRC_COMPILED)
target_include_directories(hrc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hrc PUBLIC Eigen3::Eigen Threads::Threads PRIVATE $<BUILD_INTERFACE:hrc_warnings>)
set_target_properties(hrc PROPERTIES EXPORT_NAME hrc POSITION_INDEPENDENT_CODE ON)
# No fused multiply-add where the source has a multiply and an add: the
# inference kernel's AVX-512 clone (docs/inference.md) must give the bits of the
# baseline and AVX2 clones, which have no FMA to fuse with.
target_compile_options(hrc PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
set(hrc_install_targets hrc)

# hrc::io, files: layout JSON, traces, CSV (trials, choices, trajectories),
# run files, SVG. Always compiled. nlohmann_json is private to it and
# header-only: users of the installed package neither see nor need it.
file(GLOB hrc_io_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp)
add_library(hrc_io ${hrc_io_sources})
add_library(hrc::io ALIAS hrc_io)
target_link_libraries(hrc_io PUBLIC hrc PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                                                $<BUILD_INTERFACE:hrc_warnings>)
set_target_properties(hrc_io PROPERTIES EXPORT_NAME io POSITION_INDEPENDENT_CODE ON)
list(APPEND hrc_install_targets hrc_io)

# hrc::glpk, the MILP allocator: the only target that sees glpk.h (GPL: kept
# out of hrc::hrc and hrc::io). Always compiled.
if(HRC_WITH_GLPK)
  find_package(GLPK REQUIRED)
  file(GLOB hrc_glpk_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/glpk/*.cpp)
  add_library(hrc_glpk ${hrc_glpk_sources})
  add_library(hrc::glpk ALIAS hrc_glpk)
  target_link_libraries(hrc_glpk PUBLIC hrc PRIVATE GLPK::GLPK $<BUILD_INTERFACE:hrc_warnings>)
  set_target_properties(hrc_glpk PROPERTIES EXPORT_NAME glpk POSITION_INDEPENDENT_CODE ON)
  target_compile_definitions(hrc_glpk PUBLIC HRC_HAS_GLPK=1)
  list(APPEND hrc_install_targets hrc_glpk)
endif()

# hrc::study, the paper's experiment for real participants (docs/study.md):
# its design, the SQLite store, the HTTP-free StudyService and the export.
# Built for hrc's own CLI (hrc serve, hrc study export) and tests; not
# installed (its API speaks nlohmann_json, and it needs SQLite).
if(HRC_BUILD_APPS OR HRC_BUILD_TESTS)
  find_package(SQLite3 REQUIRED)
  file(GLOB hrc_study_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/study/*.cpp)
  add_library(hrc_study STATIC ${hrc_study_sources})
  add_library(hrc::study ALIAS hrc_study)
  target_link_libraries(hrc_study PUBLIC hrc hrc_io nlohmann_json::nlohmann_json
                                  PRIVATE SQLite::SQLite3 hrc_warnings)
  # Its trials are set up through hrc/trial_setup.hpp, whose allocator factory
  # must see the same HRC_HAS_GLPK as the CLI's that links it.
  if(HRC_WITH_GLPK)
    target_link_libraries(hrc_study PUBLIC hrc_glpk)
  endif()
endif()

# Installation: find_package(hrc CONFIG) gives hrc::hrc, hrc::io and (when
# built) hrc::glpk; the headers include hrc/impl/ for header-only use.
install(TARGETS ${hrc_install_targets} EXPORT hrcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/hrc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN study EXCLUDE)
set(hrc_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/hrc)
install(EXPORT hrcTargets NAMESPACE hrc:: DESTINATION ${hrc_cmake_dir})
configure_package_config_file(cmake/hrcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/hrcConfig.cmake
                              INSTALL_DESTINATION ${hrc_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hrcConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hrcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/hrcConfigVersion.cmake
              cmake/FindGLPK.cmake DESTINATION ${hrc_cmake_dir})
# The shipped layouts, the paper's stimuli among them: data/layouts/paper is
# installed as <prefix>/share/hrc/layouts/paper (HRC_INSTALL_DATADIR/layouts/paper),
# where the installed CLI looks for them relative to its own prefix.
set(HRC_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/hrc)
install(DIRECTORY data/layouts DESTINATION ${HRC_INSTALL_DATADIR})

if(HRC_BUILD_APPS)
  add_subdirectory(apps/hrc)
  # With BUILD_SHARED_LIBS the installed CLI finds hrc's libraries beside its own prefix.
  file(RELATIVE_PATH hrc_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
  set_target_properties(hrc_cli PROPERTIES INSTALL_RPATH "$ORIGIN/${hrc_bin_to_lib}")
endif()
if(HRC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HRC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(HRC_PYTHON)
  add_subdirectory(python)
endif()
