rangemap_add_test(test_kernel_level SOURCES test_kernel_level.cpp LIBS rangemap::core)

# The same binary with the level forced from the environment, as a user would force it.
add_test(NAME core.kernel_level_from_environment
         COMMAND test_kernel_level --gtest_filter=KernelLevelEnvironment.*)
set_tests_properties(core.kernel_level_from_environment PROPERTIES
  ENVIRONMENT "RANGEMAP_KERNEL=scalar" SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
