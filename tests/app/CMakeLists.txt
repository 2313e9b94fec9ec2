# Robot file loading and validation (host/app/robot_config.hpp). GE_ROBOTS_DIR points at the
# shipped robot files; the test lists the folder when it runs, so a new file is tested
# without touching this file.
add_executable(ge_config_tests robot_config_test.cpp)
target_link_libraries(ge_config_tests PRIVATE ge_config gmock gtest_main ge_warnings)
target_compile_definitions(ge_config_tests
                           PRIVATE GE_ROBOTS_DIR="${CMAKE_SOURCE_DIR}/host/app/robots")
gtest_discover_tests(ge_config_tests PROPERTIES LABELS "unit" DISCOVERY_MODE PRE_TEST)

# The groundeye command line: --help, the subcommands, and errors written for the user.
# Usage errors exit 2, like config errors. Each case: name, expected exit code, a regex the output must match, then the arguments.
set(GE_CLI_OUT ${CMAKE_CURRENT_BINARY_DIR}/cli-out)
function(ge_cli_test name rc regex)
  add_test(NAME Cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:groundeye>;${ARGN}" -DEXPECT_RC=${rc}
                   "-DEXPECT=${regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_cli.cmake)
  set_tests_properties(Cli.${name} PROPERTIES LABELS "app")
endfunction()

ge_cli_test(HelpListsTheSubcommands 0 "run.*config" --help)
ge_cli_test(VersionIsPrinted 0 "groundeye 0\\.1\\.0" --version)
ge_cli_test(NoSubcommandIsAnError 2 "subcommand is required" )
ge_cli_test(RunHelpExplainsItsOptions 0 "--frames.*--unpaced.*--out" run --help)
ge_cli_test(UnknownOptionIsNamed 2 "--bogus" run --bogus)
ge_cli_test(NonNumericFramesIsNamed 2 "--frames" run --frames lots)
ge_cli_test(MissingConfigFileIsNamed 2 "nope\\.yaml" run --config nope.yaml)
ge_cli_test(ConfigCheckAcceptsTheShippedRobots 0 "demo\\.yaml: ok.*tracked-webcam-example\\.yaml: ok"
            config check ${CMAKE_SOURCE_DIR}/host/app/robots/demo.yaml
            ${CMAKE_SOURCE_DIR}/host/app/robots/tracked-webcam-example.yaml)
ge_cli_test(ConfigCheckNamesTheUnknownKeyAndSuggestsOne 2 "typo_robot\\.yaml.*camra.*did you mean 'camera'"
            config check ${CMAKE_CURRENT_SOURCE_DIR}/data/typo_robot.yaml)
ge_cli_test(ConfigCheckNamesTheBadValueAndWhatIsAllowed 2 "bad_width_robot\\.yaml:6:[0-9]+: camera\\.width: 641.*even"
            config check ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_width_robot.yaml)
ge_cli_test(RunWithABadRobotFileStopsBeforeStarting 2 "camera\\.width: 641"
            run --config ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_width_robot.yaml)
ge_cli_test(ConfigShowPrintsTheDemoRobot 0 "driver: mock" config show)
ge_cli_test(ConfigSchemaListsKeys 0 "camera\\.width.*pipeline\\.ring_capacity" config schema)
ge_cli_test(RunProcessesFramesAndSaysWhereTheResultsAre 0
            "preprocess.*results: .*stats\\.json, .*frame\\.png"
            run --frames 60 --unpaced --out ${GE_CLI_OUT}/run)
