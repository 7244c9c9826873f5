# hrc's examples, built against an installed hrc:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/hrc && cmake --build build-examples
# Examples 01-03 need only hrc::hrc (and build header-only too: see each file's
# first lines); 04 reads layout files (hrc::io).
cmake_minimum_required(VERSION 3.25)
project(hrc_examples LANGUAGES CXX)

find_package(hrc 0.1 CONFIG REQUIRED)

foreach(example 01_allocate_layout 02_infer_goal 03_online_replanning 05_own_human_model)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE hrc::hrc)
endforeach()
add_executable(04_own_robot_policy 04_own_robot_policy.cpp)
target_link_libraries(04_own_robot_policy PRIVATE hrc::hrc hrc::io)
