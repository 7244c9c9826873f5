find_package(CLI11 REQUIRED)
file(GLOB hrc_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# A web page's three files (HTML, CSS, JS) become a header of raw string
# literals at build time, generated/NAME_assets.hpp in NAME_assets
# (embed_page.cmake): edits to those files rebuild the CLI.
function(hrc_embed_page name dir html css js comment)
  set(header ${CMAKE_CURRENT_BINARY_DIR}/generated/${name}_assets.hpp)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${CMAKE_COMMAND} -DOUT=${header} -DNAMESPACE=hrc::cli::${name}_assets -DHTML=${dir}/${html}
            -DCSS=${dir}/${css} -DJS=${dir}/${js} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
    DEPENDS ${dir}/${html} ${dir}/${css} ${dir}/${js} ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
    COMMENT "Embedding ${comment}"
    VERBATIM)
  set(hrc_${name}_header ${header} PARENT_SCOPE)
endfunction()

# The replay page's template (under replay/).
hrc_embed_page(replay ${CMAKE_CURRENT_SOURCE_DIR}/replay replay.html replay.css replay.js "the hrc replay page template")

# hrc serve (apps/hrc/serve/, docs/study.md): the study library hrc::study
# (src/study/) behind cpp-httplib (Debian's libcpp-httplib-dev, through
# pkg-config: its flags must match how Debian built it).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HRC_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
set(hrc_serve_dir ${CMAKE_CURRENT_SOURCE_DIR}/serve)

set(hrc_serve_web ${hrc_serve_dir}/web)
hrc_embed_page(serve ${hrc_serve_web} index.html study.css study.js "the hrc serve page")
# The live monitor's page (docs/study.md "The monitor").
hrc_embed_page(monitor ${hrc_serve_web} monitor.html monitor.css monitor.js "the hrc serve monitor")

# The study's HTTP client for the load and fuzz tests (tests/cli/serve.sh).
add_executable(hrc_study_client ${hrc_serve_dir}/study_client.cpp)
target_link_libraries(hrc_study_client PRIVATE PkgConfig::HRC_HTTPLIB nlohmann_json::nlohmann_json hrc_warnings)

add_executable(hrc_cli ${hrc_cli_sources} ${hrc_replay_header} ${hrc_serve_dir}/study_server.cpp
                       ${hrc_serve_dir}/stop_signals.cpp ${hrc_serve_dir}/http_hardening.cpp
                       ${hrc_serve_dir}/study_routes.cpp ${hrc_serve_dir}/serve_commands.cpp
                       ${hrc_serve_dir}/connection_server.cpp ${hrc_serve_header} ${hrc_monitor_header})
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
