# A tiny project that uses hrc the two supported CMake ways (README "Using hrc from C++"):
#   cmake -S . -B b -DCMAKE_PREFIX_PATH=<prefix>     find_package(hrc CONFIG) on an installed hrc
#   cmake -S . -B b -DHRC_SOURCE_DIR=<hrc source>    add_subdirectory(<hrc source>)
cmake_minimum_required(VERSION 3.25)
project(hrc_consumer LANGUAGES CXX)

if(HRC_SOURCE_DIR)
  add_subdirectory(${HRC_SOURCE_DIR} hrc)
  # hrc's own tests, apps and benchmarks are for hrc's developers, not for its users.
  foreach(target IN ITEMS hrc_tests hrc_cli hrc_bench)
    if(TARGET ${target})
      message(FATAL_ERROR "hrc as a subproject defines its developer target ${target}")
    endif()
  endforeach()
  # Its three targets, under the names find_package gives them.
  foreach(target IN ITEMS hrc::hrc hrc::io)
    if(NOT TARGET ${target})
      message(FATAL_ERROR "hrc as a subproject does not define ${target}")
    endif()
  endforeach()
  if(HRC_WITH_GLPK AND NOT TARGET hrc::glpk)
    message(FATAL_ERROR "hrc as a subproject was configured with GLPK but does not define hrc::glpk")
  endif()
else()
  find_package(hrc 0.1 CONFIG REQUIRED)
  # The installed core's interface is Eigen and the standard library: no
  # nlohmann_json (private to hrc::io) and no GLPK (private to hrc::glpk).
  # (Not checked for add_subdirectory: there hrc::hrc still links
  # nlohmann_json privately, for the engine's trace, until that moves to hrc::io.)
  get_target_property(hrc_core_links hrc::hrc INTERFACE_LINK_LIBRARIES)
  if(hrc_core_links MATCHES "nlohmann|GLPK|glpk")
    message(FATAL_ERROR "hrc::hrc's interface links ${hrc_core_links}: only Eigen and Threads belong there")
  endif()
endif()

# Files and allocators: hrc::io, and hrc::glpk when hrc has it.
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hrc::hrc hrc::io)
if(TARGET hrc::glpk)
  target_link_libraries(consumer PRIVATE hrc::glpk)
endif()

# The header-only check's program against the precompiled core alone. The
# include guards of nlohmann/json.hpp and glpk.h are defined, so the build
# fails if hrc::hrc's headers reach for either.
add_executable(consumer_core header_only.cpp header_only_second.cpp)
target_link_libraries(consumer_core PRIVATE hrc::hrc)
target_compile_definitions(consumer_core PRIVATE INCLUDE_NLOHMANN_JSON_HPP_ GLPK_H)
