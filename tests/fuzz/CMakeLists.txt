# Fuzzing the scenario loader (docs/validation.md, "Fuzzing"). fuzz_scenario is a standalone
# mutation driver built with the project's compiler; the same source is a libFuzzer target when
# compiled with clang++ -fsanitize=fuzzer -DTK_FUZZ_LIBFUZZER. The smoke run below is part of
# the test suite (and so of CI); the long run is documented in docs/validation.md.
add_executable(fuzz_scenario fuzz_scenario.cpp)
target_link_libraries(fuzz_scenario PRIVATE targetkit::targetkit fmt::fmt)
add_test(NAME fuzz_scenario_smoke
         COMMAND fuzz_scenario --corpus ${CMAKE_SOURCE_DIR}/scenarios --runs 3000 --seed 1
                 --timeout-s 10 --artifacts ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
set_tests_properties(fuzz_scenario_smoke PROPERTIES TIMEOUT 300)
