# hrc's Python module (docs/python.md): -DHRC_PYTHON=ON. The package is
# assembled in the build tree (build/python/hrc: the compiled _hrc and the
# Python files), where the tests import it, and `cmake --install` puts it in
# <prefix>/${HRC_PYTHON_INSTALL_DIR}/hrc.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

# The static libraries go into the module, a shared object.
set_target_properties(hrc hrc_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(HRC_WITH_GLPK)
  set_target_properties(hrc_glpk PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

pybind11_add_module(hrc_python MODULE src/module.cpp src/layouts.cpp src/allocation.cpp src/inference.cpp src/replanner.cpp
                    src/env.cpp src/fit.cpp src/simulation.cpp)
set_target_properties(hrc_python PROPERTIES OUTPUT_NAME _hrc LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/hrc)
target_link_libraries(hrc_python PRIVATE hrc::hrc hrc::io nlohmann_json::nlohmann_json)
if(HRC_WITH_GLPK)
  target_link_libraries(hrc_python PRIVATE hrc::glpk)
endif()
target_compile_definitions(hrc_python PRIVATE HRC_VERSION="${PROJECT_VERSION}")

# The shipped layouts (hrc.stimulus): the source tree's data/ from the build
# tree, <prefix>/share/hrc from an installed package (found relative to it);
# with HRC_PYTHON_BUNDLE_DATA, hrc/data inside the package itself, and no
# source tree: a wheel (pyproject.toml, setup.py) is installed without the
# tree it was built from, and beside no share/hrc.
option(HRC_PYTHON_BUNDLE_DATA "The shipped layouts in the Python package (hrc/data/layouts), as in the wheel" OFF)
execute_process(COMMAND ${Python3_EXECUTABLE} -c
                "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', {'base': '', 'platbase': ''}).lstrip('/'))"
                OUTPUT_VARIABLE hrc_python_default_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
set(HRC_PYTHON_INSTALL_DIR ${hrc_python_default_dir} CACHE STRING
    "where cmake --install puts the Python package hrc, relative to the prefix")
if(HRC_PYTHON_BUNDLE_DATA)
  target_compile_definitions(hrc_python PRIVATE HRC_DATA_DIR="" HRC_INSTALLED_DATA="data")
  # Copied at every build (a few small files), so the package never holds an old layout set.
  add_custom_target(hrc_python_data COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/hrc/data
                    COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/data/layouts
                            ${CMAKE_CURRENT_BINARY_DIR}/hrc/data/layouts
                    COMMENT "The shipped layouts into the Python package (python/hrc/data)")
  add_dependencies(hrc_python hrc_python_data)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/layouts DESTINATION ${HRC_PYTHON_INSTALL_DIR}/hrc/data)
else()
  file(RELATIVE_PATH hrc_python_to_data ${CMAKE_INSTALL_PREFIX}/${HRC_PYTHON_INSTALL_DIR}/hrc
       ${CMAKE_INSTALL_PREFIX}/${HRC_INSTALL_DATADIR})
  target_compile_definitions(hrc_python PRIVATE HRC_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                                HRC_INSTALLED_DATA="${hrc_python_to_data}")
endif()

set(hrc_python_files __init__.py __init__.pyi env.py env.pyi py.typed)
foreach(f IN LISTS hrc_python_files)
  configure_file(hrc/${f} ${CMAKE_CURRENT_BINARY_DIR}/hrc/${f} COPYONLY)
endforeach()
list(TRANSFORM hrc_python_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/hrc/)
install(TARGETS hrc_python LIBRARY DESTINATION ${HRC_PYTHON_INSTALL_DIR}/hrc)
install(FILES ${hrc_python_files} DESTINATION ${HRC_PYTHON_INSTALL_DIR}/hrc)

if(HRC_BUILD_TESTS AND TARGET hrc_cli)
  # pytest with the interpreter the module was built for (Debian's /usr/bin/python3
  # has pytest, numpy and pandas: scripts/setup); the CLI to compare with.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600
                       ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};HRC_BINARY=$<TARGET_FILE:hrc_cli>;HRC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
if(HRC_BUILD_TESTS)
  # pip install of the source tree into a fresh virtual environment, offline: the package a user
  # gets (pyproject.toml, setup.py), its version, stimuli and results against this build's module.
  # It builds the module once more (Release, unity: about 105 s of CPU, user and system, on the
  # 2-core machine of docs/performance.md), so it starts first.
  add_test(NAME python.pip COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/pip_install.sh ${PROJECT_SOURCE_DIR}
                                   ${Python3_EXECUTABLE} ${PROJECT_VERSION} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.pip PROPERTIES TIMEOUT 900 COST 170)
endif()
