# Packaging tests: a consumer built against the installed package (find_package), and one
# that pulls the source tree in with add_subdirectory.
set(_pkg ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME packaging.install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${_pkg}/prefix)
set_tests_properties(packaging.install PROPERTIES FIXTURES_SETUP optimark_installed LABELS packaging)

add_test(NAME packaging.find_package
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
    ${CMAKE_CURRENT_SOURCE_DIR}/find_package ${_pkg}/find_package
    --build-generator ${CMAKE_GENERATOR}
    --build-options -DCMAKE_PREFIX_PATH=${_pkg}/prefix
    --test-command consumer)
set_tests_properties(packaging.find_package PROPERTIES FIXTURES_REQUIRED optimark_installed
  LABELS packaging)

add_test(NAME packaging.add_subdirectory
  COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test
    ${CMAKE_CURRENT_SOURCE_DIR}/add_subdirectory ${_pkg}/add_subdirectory
    --build-generator ${CMAKE_GENERATOR}
    --build-options -DOPTIMARK_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    --test-command consumer)
set_tests_properties(packaging.add_subdirectory PROPERTIES LABELS packaging)
