find_package(Catch2 2 REQUIRED)
include(Catch)

file(GLOB hrc_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hrc_tests ${hrc_test_sources})
# nlohmann_json: test_layout.cpp checks the core's JSON quoting against it.
target_link_libraries(hrc_tests PRIVATE hrc::hrc hrc::io Catch2::Catch2 nlohmann_json::nlohmann_json hrc_warnings)
if(HRC_WITH_GLPK)
  target_link_libraries(hrc_tests PRIVATE hrc::glpk)
endif()
target_compile_definitions(hrc_tests PRIVATE HRC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             HRC_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The study library (src/study/, built with the tests).
target_sources(hrc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/study/test_study.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/study/test_enrolment.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/study/test_keys.cpp
                                 ${CMAKE_CURRENT_SOURCE_DIR}/study/test_migration.cpp)
target_link_libraries(hrc_tests PRIVATE hrc::study)
if(HRC_SANITIZE)
  # Under AddressSanitizer and UBSan (scripts/test's second build) the tests
  # look for memory errors and undefined behaviour, which 100 random cases per
  # property test reach as well as the Release build's 500, at a fifth of the
  # time. The [large] tests (a statistical check on a large sample, or the
  # paper's 60 decision trees: 40 to 60 s each here) are left to the Release
  # build: the code they run, the sanitized build runs in smaller tests.
  # (Any spec also matches the hidden [.] tests, which must stay out too.)
  catch_discover_tests(hrc_tests TEST_SPEC "~[large]~[.]" EXTRA_ARGS --property-cases 100)
else()
  catch_discover_tests(hrc_tests)
endif()

# CLI tests drive the real binary: a shell script per area, under tests/cli/.
if(HRC_BUILD_APPS)
  file(GLOB hrc_cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
  foreach(script IN LISTS hrc_cli_tests)
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME cli.${name} COMMAND bash ${script} $<TARGET_FILE:hrc_cli> ${PROJECT_SOURCE_DIR})
  endforeach()

  # Pages in headless Chromium (node, playwright-core and chromium from scripts/setup):
  # tests/browser/NAME.test.js HRC_BINARY SOURCE_DIR as ctest browser.NAME.
  find_program(HRC_NODE node)
  function(hrc_browser_test name)
    if(HRC_NODE)
      add_test(NAME browser.${name} COMMAND ${HRC_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/${name}.test.js
                                            $<TARGET_FILE:hrc_cli> ${PROJECT_SOURCE_DIR})
    else()
      add_test(NAME browser.${name} COMMAND bash -c "echo 'FAIL: node is not installed: run scripts/setup'; exit 1")
    endif()
    set_tests_properties(browser.${name} PROPERTIES TIMEOUT 300)
  endfunction()
  hrc_browser_test(replay)    # hrc replay's pages against their traces
  hrc_browser_test(study)     # a whole participant session of hrc serve, by clicking (docs/study.md)
  hrc_browser_test(platform)  # the platforms' URL parameters, their exits and the monitor (docs/study.md)
  hrc_browser_test(keys)      # the keys study of hrc serve --control keys, steered by key presses (docs/study.md)
  set_tests_properties(cli.serve cli.serve_restart cli.serve_load cli.serve_capacity PROPERTIES TIMEOUT 600)
endif()

# Every citation of docs/model.md names a section it has, every relative
# Markdown link in README.md and docs/ resolves (tests/docs/check.sh).
add_test(NAME docs.citations COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/citations.sh ${PROJECT_SOURCE_DIR})

# The installed package works for a consumer (find_package) and so does add_subdirectory.
add_test(NAME package.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
# It compares the installed core's output with package.header_only's (its fixture).
set_tests_properties(package.consumer PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED hrc_header_only_output)
# The same with BUILD_SHARED_LIBS=ON: hrc built, installed and used as shared libraries.
add_test(NAME package.consumer_shared
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} --shared)
set_tests_properties(package.consumer_shared PROPERTIES TIMEOUT 1200)
# Header-only: <hrc/hrc.hpp> with a plain compiler command, no CMake, no hrc library.
add_test(NAME package.header_only
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/header_only.sh ${PROJECT_SOURCE_DIR} ${CMAKE_CXX_COMPILER}
                 ${PROJECT_BINARY_DIR}/header_only.out)
set_tests_properties(package.header_only PROPERTIES TIMEOUT 600 FIXTURES_SETUP hrc_header_only_output)
add_test(NAME package.examples
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/examples.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(package.examples PROPERTIES TIMEOUT 900)

# Fuzz harnesses (tests/fuzz/, docs/fuzzing.md). Their committed corpus is
# replayed by an ordinary driver with any compiler: fuzz.<harness> tests. With
# -DHRC_FUZZ=ON (clang) the libFuzzer binaries fuzz_<harness> are built too;
# scripts/fuzz runs them.
file(GLOB hrc_fuzz_harnesses CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
foreach(harness IN LISTS hrc_fuzz_harnesses)
  get_filename_component(target ${harness} NAME_WE)
  string(REGEX REPLACE "^fuzz_" "" name ${target})
  add_executable(${target}_replay ${harness} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE hrc::hrc hrc::io hrc_warnings)
  add_test(NAME fuzz.${name} COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
  if(HRC_FUZZ)
    add_executable(${target} ${harness})
    target_link_libraries(${target} PRIVATE hrc::hrc hrc::io hrc_warnings)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()

# The longest tests first: without timings of its own (a fresh clone, CI),
# ctest -j starts tests in descending COST (about their seconds on the 2-core
# CI machine), so that no long one runs alone at the end while a core idles.
set_tests_properties(package.consumer_shared PROPERTIES COST 160)
set_tests_properties(package.consumer PROPERTIES COST 150)
set_tests_properties(package.examples PROPERTIES COST 85)
set_tests_properties(package.header_only PROPERTIES COST 40)
if(HRC_BUILD_APPS)
  set_tests_properties(cli.analysis PROPERTIES COST 80)
  set_tests_properties(cli.study_analysis PROPERTIES COST 55)
  set_tests_properties(browser.study PROPERTIES COST 40)
  set_tests_properties(cli.experiment PROPERTIES COST 30)
  set_tests_properties(cli.serve PROPERTIES COST 25)
  set_tests_properties(cli.serve_capacity PROPERTIES COST 30)
  set_tests_properties(cli.serve_bursts PROPERTIES COST 22)
  set_tests_properties(browser.replay PROPERTIES COST 20)
endif()
