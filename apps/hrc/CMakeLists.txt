find_package(CLI11 REQUIRED)
file(GLOB hrc_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The replay page's template (HTML, CSS, JS under replay/) becomes a header of
# raw string literals at build time: edits to those files rebuild the CLI.
set(hrc_replay_dir ${CMAKE_CURRENT_SOURCE_DIR}/replay)
set(hrc_replay_header ${CMAKE_CURRENT_BINARY_DIR}/generated/replay_assets.hpp)
add_custom_command(
  OUTPUT ${hrc_replay_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${hrc_replay_header} -DHTML=${hrc_replay_dir}/replay.html
          -DCSS=${hrc_replay_dir}/replay.css -DJS=${hrc_replay_dir}/replay.js -P ${hrc_replay_dir}/embed.cmake
  DEPENDS ${hrc_replay_dir}/replay.html ${hrc_replay_dir}/replay.css ${hrc_replay_dir}/replay.js
          ${hrc_replay_dir}/embed.cmake
  COMMENT "Embedding the hrc replay page template"
  VERBATIM)

add_executable(hrc_cli ${hrc_cli_sources} ${hrc_replay_header})
set_target_properties(hrc_cli PROPERTIES OUTPUT_NAME hrc)
target_include_directories(hrc_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hrc_cli PRIVATE hrc::hrc hrc::io CLI11::CLI11 nlohmann_json::nlohmann_json hrc_warnings)
if(HRC_WITH_GLPK)
  target_link_libraries(hrc_cli PRIVATE hrc::glpk)
endif()
# The shipped stimuli (stimuli.cpp): a binary in this build tree reads the
# source tree's data/; any other, <prefix>/share/hrc/layouts/paper.
target_compile_definitions(hrc_cli PRIVATE HRC_VERSION="${PROJECT_VERSION}" HRC_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                           HRC_BUILD_DIR="${PROJECT_BINARY_DIR}")
install(TARGETS hrc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
