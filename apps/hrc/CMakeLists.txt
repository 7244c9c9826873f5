find_package(CLI11 REQUIRED)
file(GLOB hrc_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# The replay page's template (HTML, CSS, JS under replay/) becomes a header of
# raw string literals at build time: edits to those files rebuild the CLI.
set(hrc_replay_dir ${CMAKE_CURRENT_SOURCE_DIR}/replay)
set(hrc_replay_header ${CMAKE_CURRENT_BINARY_DIR}/generated/replay_assets.hpp)
add_custom_command(
  OUTPUT ${hrc_replay_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${hrc_replay_header} -DNAMESPACE=hrc::cli::replay_assets
          -DHTML=${hrc_replay_dir}/replay.html -DCSS=${hrc_replay_dir}/replay.css -DJS=${hrc_replay_dir}/replay.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS ${hrc_replay_dir}/replay.html ${hrc_replay_dir}/replay.css ${hrc_replay_dir}/replay.js
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  COMMENT "Embedding the hrc replay page template"
  VERBATIM)

# hrc serve (apps/hrc/serve/, docs/study.md): the study library hrc::study
# (src/study/) behind cpp-httplib (Debian's libcpp-httplib-dev, through
# pkg-config: its flags must match how Debian built it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HRC_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(hrc_serve_dir ${CMAKE_CURRENT_SOURCE_DIR}/serve)

set(hrc_serve_web ${hrc_serve_dir}/web)
set(hrc_serve_header ${CMAKE_CURRENT_BINARY_DIR}/generated/serve_assets.hpp)
add_custom_command(
  OUTPUT ${hrc_serve_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${hrc_serve_header} -DNAMESPACE=hrc::cli::serve_assets
          -DHTML=${hrc_serve_web}/index.html -DCSS=${hrc_serve_web}/study.css -DJS=${hrc_serve_web}/study.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS ${hrc_serve_web}/index.html ${hrc_serve_web}/study.css ${hrc_serve_web}/study.js
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  COMMENT "Embedding the hrc serve page"
  VERBATIM)

# The live monitor's page (docs/study.md "The monitor"), embedded the same way.
set(hrc_monitor_header ${CMAKE_CURRENT_BINARY_DIR}/generated/monitor_assets.hpp)
add_custom_command(
  OUTPUT ${hrc_monitor_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${hrc_monitor_header} -DNAMESPACE=hrc::cli::monitor_assets
          -DHTML=${hrc_serve_web}/monitor.html -DCSS=${hrc_serve_web}/monitor.css -DJS=${hrc_serve_web}/monitor.js
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS ${hrc_serve_web}/monitor.html ${hrc_serve_web}/monitor.css ${hrc_serve_web}/monitor.js
          ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  COMMENT "Embedding the hrc serve monitor"
  VERBATIM)

# The study's HTTP client for the load and fuzz tests (tests/cli/serve.sh).
add_executable(hrc_study_client ${hrc_serve_dir}/study_client.cpp)
target_link_libraries(hrc_study_client PRIVATE PkgConfig::HRC_HTTPLIB nlohmann_json::nlohmann_json hrc_warnings)

add_executable(hrc_cli ${hrc_cli_sources} ${hrc_replay_header} ${hrc_serve_dir}/study_server.cpp
                       ${hrc_serve_dir}/serve_commands.cpp ${hrc_serve_dir}/refusing_thread_pool.cpp
                       ${hrc_serve_header} ${hrc_monitor_header})
set_target_properties(hrc_cli PROPERTIES OUTPUT_NAME hrc)
target_include_directories(hrc_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(hrc_cli PRIVATE hrc::hrc hrc::io hrc::study PkgConfig::HRC_HTTPLIB CLI11::CLI11
                              nlohmann_json::nlohmann_json hrc_warnings)
if(HRC_WITH_GLPK)
  target_link_libraries(hrc_cli PRIVATE hrc::glpk)
endif()
# The shipped stimuli (stimuli.cpp): a binary in this build tree reads the
# source tree's data/; any other, <prefix>/share/hrc/layouts/paper.
target_compile_definitions(hrc_cli PRIVATE HRC_VERSION="${PROJECT_VERSION}" HRC_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                           HRC_BUILD_DIR="${PROJECT_BINARY_DIR}")
install(TARGETS hrc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
