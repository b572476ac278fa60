# Examples: each is built, and run by the tests (ctest label "examples").
foreach(example minimal custom_metric custom_cluster_policy custom_method)
  add_executable(example_${example} ${example}.cpp)
  target_link_libraries(example_${example} PRIVATE optimark::optimark optimark_dev_flags)
  if(OPTIMARK_BUILD_TESTS)
    add_test(NAME examples.${example} COMMAND example_${example})
    set_tests_properties(examples.${example} PROPERTIES LABELS examples TIMEOUT 120)
  endif()
endforeach()
