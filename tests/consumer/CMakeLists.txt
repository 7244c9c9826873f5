# A tiny project that uses hrc the two supported ways (README "Using hrc from CMake"):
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
else()
  find_package(hrc 0.1 CONFIG REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hrc::hrc)
if(TARGET hrc::glpk)
  target_link_libraries(consumer PRIVATE hrc::glpk)
endif()
