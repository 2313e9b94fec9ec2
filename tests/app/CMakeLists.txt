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

# The same, and a file the command writes must match file_regex.
function(ge_cli_file_test name rc regex file file_regex)
  add_test(NAME Cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:groundeye>;${ARGN}" -DEXPECT_RC=${rc}
                   "-DEXPECT=${regex}" "-DEXPECT_FILE=${file}" "-DEXPECT_FILE_MATCHES=${file_regex}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_cli.cmake)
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
ge_cli_test(ConfigCheckAcceptsTheRealDriverRobots 0
            "odrive-tracked\\.yaml: ok.*motors odrive_can.*zlac-wheeled\\.yaml: ok.*motors zlac_modbus"
            config check ${CMAKE_SOURCE_DIR}/host/app/robots/odrive-tracked.yaml
            ${CMAKE_SOURCE_DIR}/host/app/robots/zlac-wheeled.yaml)
ge_cli_test(ConfigShowPrintsTheDemoRobot 0 "driver: mock" config show)
ge_cli_test(ConfigSchemaListsKeys 0 "camera\\.width.*pipeline\\.ring_capacity" config schema)
ge_cli_test(RunProcessesFramesAndSaysWhereTheResultsAre 0
            "preprocess.*segment.*results: .*stats\\.json, .*frame\\.png, .*floor\\.png"
            run --frames 60 --unpaced --out ${GE_CLI_OUT}/run)

# label and eval on generated images (a fixture writes them first).
add_executable(ge_make_test_images make_test_images.cpp)
target_link_libraries(ge_make_test_images PRIVATE ge::opencv_core ge::opencv_imgcodecs ge_warnings)
set(GE_LABEL_DIR ${CMAKE_CURRENT_BINARY_DIR}/label-data)
add_test(NAME Cli.MakeLabelTestImages COMMAND ge_make_test_images ${GE_LABEL_DIR})
set_tests_properties(Cli.MakeLabelTestImages PROPERTIES FIXTURES_SETUP label_images LABELS "app")
ge_cli_test(LabelWritesAMaskAndOverlayPerImage 0 "labelled 2 images"
            label ${GE_LABEL_DIR}/images --out ${GE_LABEL_DIR}/pred)
ge_cli_test(EvalScoresTheLabelledImages 0 "frames +2.*tanimoto_mean +0\\.9"
            eval --pred ${GE_LABEL_DIR}/pred --gt ${GE_LABEL_DIR}/gt)
ge_cli_test(LabelNamesACorruptFileAndGoesOn 1 "labelled 1 image.*broken\\.png: cannot decode"
            label ${GE_LABEL_DIR}/broken.png ${GE_LABEL_DIR}/images/landscape.png --out ${GE_LABEL_DIR}/pred2)
ge_cli_test(LabelNamesAMissingInput 1 "nowhere\\.png: no such file"
            label ${GE_LABEL_DIR}/nowhere.png --out ${GE_LABEL_DIR}/pred3)
ge_cli_test(EvalNamesAMaskOfTheWrongSize 1 "must have its image's size"
            eval --pred ${GE_LABEL_DIR}/pred --gt ${GE_LABEL_DIR}/gt_wrong_size)
set_tests_properties(Cli.LabelWritesAMaskAndOverlayPerImage Cli.LabelNamesACorruptFileAndGoesOn
                     Cli.LabelNamesAMissingInput PROPERTIES FIXTURES_REQUIRED label_images)
set_tests_properties(Cli.LabelWritesAMaskAndOverlayPerImage PROPERTIES FIXTURES_SETUP label_masks)
set_tests_properties(Cli.EvalScoresTheLabelledImages Cli.EvalNamesAMaskOfTheWrongSize
                     PROPERTIES FIXTURES_REQUIRED "label_images;label_masks")

# groundeye sim (issue 3).
ge_cli_test(SimHelpExplainsItsOptions 0 "goal.*joystick.*--world.*--trials.*--seed.*--out.*--no-distance" sim --help)
ge_cli_test(SimRunsTheDefaultWorldAndSaysWhereTheResultsAre 0
            "groundeye sim: default, seed 1: 20 frames .* collisions.*cli-out/sim.*distance: median relative error [0-9.]+% within 5 m"
            sim --frames 20 --out ${GE_CLI_OUT}/sim)
ge_cli_test(SimRunsAScenarioWorld 0 "outdoor-stones, seed 18: 5 frames"
            sim --world ${CMAKE_SOURCE_DIR}/hal/sim/worlds/outdoor-stones.yaml --frames 5 -q
            --no-distance --out ${GE_CLI_OUT}/sim-outdoor)
ge_cli_test(SimTrialsRunRandomWorlds 0 "random x2 trials, seed 3: 20 frames.*goals reached [0-9]+/[0-9]+"
            sim --trials 2 --seed 3 --trial-seconds 2 --no-distance -q --out ${GE_CLI_OUT}/sim-trials)
# metrics.json scores the trials' views one by one too: view k of both rooms together, 10
# entries of 2 frames each (CMake's regex has no {n}: the entry is written out 10 times).
set(view_entry "\\{\"pixel_accuracy\": [0-9.e-]+, [^}]*\"frames\": 2\\}")
string(REPEAT "${view_entry}, +" 9 nine_views)
ge_cli_file_test(SimTrialsScoreEachViewAcrossTheRooms 0 "random x2 trials, seed 3: 20 frames"
                 ${GE_CLI_OUT}/sim-trials-views/metrics.json
                 "\"segmentation_by_view\": \\[ +${nine_views}${view_entry} +\\],"
                 sim --trials 2 --seed 3 --no-navigation --no-distance -q
                 --out ${GE_CLI_OUT}/sim-trials-views)
# The drives are scored too, every frame (2 s at 30 frames/s: 61), in the trial's navigation
# and in the navigation summary (the second room has no reachable goal and is not driven).
set(drive_seg "\"segmentation\": \\{\"pixel_accuracy\": [0-9.e-]+, [^}]*\"frames\": 61\\}")
ge_cli_file_test(SimTrialsScoreEveryFrameOfTheDrives 0 "random x2 trials, seed 3: 20 frames"
                 ${GE_CLI_OUT}/sim-trials-drives/metrics.json
                 "\"navigation\": \\{\"runs\": 1, [^\n]*${drive_seg}.*\"planner_cycles_by_stop_reason\": \\{[^}]*\\}, ${drive_seg}\\}"
                 sim --trials 2 --seed 3 --trial-seconds 2 --no-distance -q
                 --out ${GE_CLI_OUT}/sim-trials-drives)
# A trial looked into alone (--trial K) logs its drive: the header, then a row per planner
# cycle, 2 s at 30 frames/s (61 cycles, none in collision).
# (CMake's regex takes few groups: the 14 numbers of a row are written out.)
string(REPEAT "[-0-9.]+," 14 drive_numbers)
set(drive_row " ${drive_numbers}\"[a-z][^\"]*\",[0-9]+,[0-9]+,0")
string(REPEAT "${drive_row}" 61 drive_rows)
ge_cli_file_test(SimTrialWritesItsDriveLog 0 "random x3 trials, seed 3: 10 frames"
                 ${GE_CLI_OUT}/sim-trial-drive/trial001_drive.csv
                 "^t_s,true_x_mm,[a-z_,]+,stop,path_points,sweep_overrides,collisions${drive_rows} $"
                 sim --trials 3 --trial 1 --seed 3 --trial-seconds 2 --overlays 0 --no-distance -q
                 --out ${GE_CLI_OUT}/sim-trial-drive)
# --out: sim creates its folder before it loads the world; the default out/sim is relative to
# the working directory that the other tests' runs share.
ge_cli_test(SimBadWorldFileIsNamed 2 "bad_world\\.yaml:4:[0-9]+: obstacles\\[0\\]\\.height_mm: -5 is not allowed"
            sim --world ${CMAKE_SOURCE_DIR}/tests/sim/data/bad_world.yaml
            --out ${GE_CLI_OUT}/sim-bad-world)
ge_cli_test(SimTrialsExcludeAWorld 2 "excludes"
            sim --trials 2 --world ${CMAKE_SOURCE_DIR}/hal/sim/worlds/default.yaml)

# groundeye devices (hal/linux/v4l2_camera.hpp); an empty folder stands for a machine
# without cameras, /dev/null's folder for one whose nodes are not cameras.
file(MAKE_DIRECTORY ${GE_CLI_OUT}/no-cameras)
ge_cli_test(DevicesHelpExplainsIt 0 "formats, frame sizes and frame.*--dir" devices --help)
ge_cli_test(DevicesWithoutCamerasSaysSo 0 "no V4L2 capture devices found in .*no-cameras \\(0 video nodes\\)"
            devices --dir ${GE_CLI_OUT}/no-cameras)
ge_cli_test(RunMotorsOffOpensNoMotorController 0 "results: .*--motors off: perception only, motors\\.driver \\(mock\\) not opened"
            run --motors off --frames 5 --unpaced --out ${GE_CLI_OUT}/run-motors-off)
ge_cli_test(RunMotorsTakesOnlyOnOrOff 2 "--motors" run --motors maybe)
# --out: run creates its folder before starting the camera; without it, the default out/run
# is relative to the working directory that the other tests' runs share.
ge_cli_test(RunNamesAMissingV4l2Camera 3 "camera \\(v4l2 /nonexistent/video9\\) did not start: /nonexistent/video9: no such device node"
            run --motors off --config ${CMAKE_CURRENT_SOURCE_DIR}/data/v4l2_missing_camera.yaml
            --out ${GE_CLI_OUT}/run-missing-camera)

# --- calibration (groundeye calibrate) ---
# Pictures rendered through the simulator's camera model (chessboard_views.hpp) with known
# intrinsics and mount; the CLI calibrates from them and ge_calibration_check_tests compares
# what it wrote with the truth. ge_calibration_tests: camera files, the floor geometry against
# OpenCV, and camera.calibration in robot files.
add_library(ge_chessboard_views STATIC chessboard_views.cpp)
target_include_directories(ge_chessboard_views PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(ge_chessboard_views PUBLIC ge_hal_sim
                      PRIVATE ge::opencv_core ge::opencv_imgcodecs ge_warnings)
add_executable(ge_make_calibration_views make_calibration_views.cpp)
target_link_libraries(ge_make_calibration_views PRIVATE ge_chessboard_views ge_warnings)

add_executable(ge_calibration_tests calibration_test.cpp)
target_link_libraries(ge_calibration_tests PRIVATE ge_config ge_chessboard_views gmock gtest_main
                      ge::opencv_core ge::opencv_imgproc ge::opencv_calib3d ge_warnings)
target_compile_definitions(ge_calibration_tests PRIVATE
                           GE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(ge_calibration_tests PROPERTIES LABELS "unit" DISCOVERY_MODE PRE_TEST)

set(GE_CALIB_DIR ${CMAKE_CURRENT_BINARY_DIR}/calibration-data)
add_test(NAME Cli.MakeCalibrationViews COMMAND ge_make_calibration_views ${GE_CALIB_DIR})
set_tests_properties(Cli.MakeCalibrationViews PROPERTIES FIXTURES_SETUP calib_views LABELS "app")
ge_cli_test(CalibrateHelpNamesItsSubcommands 0 "intrinsics.*ground" calibrate --help)
ge_cli_test(CalibrateIntrinsicsReportsTheReprojectionError 0
            "\\[8/8\\].*view 8 .*reprojection error 0\\.[0-9]+ px.*RMS reprojection error 0\\.[0-2][0-9]* px.*wrote .*camera\\.yaml"
            calibrate intrinsics ${GE_CALIB_DIR}/views --board 9x6 --square 25
            --out ${GE_CALIB_DIR}/camera.yaml)
ge_cli_test(CalibrateIntrinsicsRefusesTooFewViews 2
            "too few views: the 9x6 board was found in 2 of 2 images, at least 3"
            calibrate intrinsics ${GE_CALIB_DIR}/views/view1.png ${GE_CALIB_DIR}/views/view2.png
            --board 9x6 --square 25 --out ${GE_CALIB_DIR}/too-few.yaml)
ge_cli_test(CalibrateIntrinsicsNamesTheImagesWithoutABoard 2
            "found in 0 of 3 images.*board not found in: .*blank1\\.png, .*blank2\\.png"
            calibrate intrinsics ${GE_CALIB_DIR}/blank --board 9x6 --square 25
            --out ${GE_CALIB_DIR}/blank.yaml)
ge_cli_test(CalibrateIntrinsicsRefusesADegenerateSet 2
            "the calibration is degenerate: the board faces the same way in every view.*nothing written"
            calibrate intrinsics ${GE_CALIB_DIR}/degenerate --board 9x6 --square 25
            --out ${GE_CALIB_DIR}/degenerate.yaml)
ge_cli_test(CalibrateIntrinsicsRefusesASquareBoard 2 "--board 7x7: a square pattern"
            calibrate intrinsics ${GE_CALIB_DIR}/views --board 7x7 --square 25
            --out ${GE_CALIB_DIR}/square.yaml)
ge_cli_test(CalibrateGroundFromTheFloorBoardUpdatesTheRobotFile 0
            "board found: 9 x 6 corners.*height 3[12][0-9]\\.[0-9] mm, pitch 2[34]\\.[0-9]+ deg.*updated camera\\.mount in .*robot\\.yaml"
            calibrate ground ${GE_CALIB_DIR}/floor.png --camera ${GE_CALIB_DIR}/camera.yaml
            --board 9x6 --square 40 --board-x 450 --board-y 160 --robot ${GE_CALIB_DIR}/robot.yaml)
ge_cli_test(CalibrateGroundHandlesABoardTurnedAQuarterTurn 0
            "board found: 6 x 9 corners.*height 3[12][0-9]\\.[0-9] mm, pitch 2[34]\\.[0-9]+ deg.*yaw [12]\\.[0-9]+ deg"
            calibrate ground ${GE_CALIB_DIR}/floor_turned.png --camera ${GE_CALIB_DIR}/camera.yaml
            --board 9x6 --square 40 --board-x 450 --board-y 160)
ge_cli_test(CalibrateGroundPrintsASnippetWithoutARobotFile 0
            "robot file snippet:.camera:.  mount:.    height_mm: 3[12][0-9]\\.[0-9]"
            calibrate ground ${GE_CALIB_DIR}/floor.png --camera ${GE_CALIB_DIR}/camera.yaml
            --board 9x6 --square 40 --board-x 450 --board-y 160)
ge_cli_test(CalibrateGroundNamesAResolutionMismatch 2
            "camera\\.yaml: the camera file is for 640 x 480 images, but .*floor_small\\.png is 320 x 240"
            calibrate ground ${GE_CALIB_DIR}/floor_small.png --camera ${GE_CALIB_DIR}/camera.yaml
            --board 9x6 --square 40 --board-x 450)
ge_cli_test(CalibrateGroundNamesTheImageWithoutABoard 2
            "blank1\\.png: the 9x6 board was not found"
            calibrate ground ${GE_CALIB_DIR}/blank/blank1.png --camera ${GE_CALIB_DIR}/camera.yaml
            --board 9x6 --square 40 --board-x 450)
ge_cli_test(CalibrateGroundNamesAMalformedCameraFile 2
            "fisheye_camera_info\\.yaml:10:19: distortion_model: 'equidistant' is not supported"
            calibrate ground ${GE_CALIB_DIR}/floor.png
            --camera ${CMAKE_CURRENT_SOURCE_DIR}/data/fisheye_camera_info.yaml
            --board 9x6 --square 40 --board-x 450)
ge_cli_test(CalibrateGroundRefusesCollinearPoints 2 "three of the four points lie on one line"
            calibrate ground ${GE_CALIB_DIR}/floor.png --camera ${GE_CALIB_DIR}/camera.yaml
            "--points=100,400,500,0 200,400,600,0 300,400,700,0 400,300,800,100")
# Four floor points of the test camera (chessboard_views.hpp test_camera(): 320 mm high,
# pitched 24 degrees): the pixels are where hal/sim/camera_model.hpp projects (600, +-300) and
# (1500, +-500) mm, rounded to 0.01 px.
ge_cli_test(CalibrateGroundFromFourFloorPoints 0
            "four floor points \\(Lin et al\\. V\\.A\\):.  height 3(1[5-9]|2[0-4])\\.[0-9] mm, pitch 2(3\\.[5-9]|4\\.[0-4])[0-9] deg"
            calibrate ground ${GE_CALIB_DIR}/floor.png --camera ${GE_CALIB_DIR}/camera.yaml
            "--points=113.93,292.08,600,300 582.55,298.75,600,-300 172.69,134.62,1500,500 516.86,139.13,1500,-500")
# The same points with another camera's intrinsics (a ROS file for a 630 px lens) do not fit.
ge_cli_test(CalibrateGroundRefusesPointsThatDisagreeWithTheCamera 2
            "the points do not fit a camera with .*ros_camera_info\\.yaml's intrinsics"
            calibrate ground ${GE_CALIB_DIR}/floor.png
            --camera ${CMAKE_CURRENT_SOURCE_DIR}/data/ros_camera_info.yaml
            "--points=113.93,292.08,600,300 582.55,298.75,600,-300 172.69,134.62,1500,500 516.86,139.13,1500,-500")
set_tests_properties(
  Cli.CalibrateIntrinsicsReportsTheReprojectionError Cli.CalibrateIntrinsicsRefusesTooFewViews
  Cli.CalibrateIntrinsicsNamesTheImagesWithoutABoard Cli.CalibrateIntrinsicsRefusesADegenerateSet
  Cli.CalibrateGroundNamesAResolutionMismatch Cli.CalibrateGroundNamesTheImageWithoutABoard
  Cli.CalibrateGroundNamesAMalformedCameraFile
  PROPERTIES FIXTURES_REQUIRED calib_views)
set_tests_properties(Cli.CalibrateIntrinsicsReportsTheReprojectionError
                     PROPERTIES FIXTURES_SETUP calib_camera)
set_tests_properties(Cli.CalibrateGroundFromTheFloorBoardUpdatesTheRobotFile
                     Cli.CalibrateGroundPrintsASnippetWithoutARobotFile
                     Cli.CalibrateGroundHandlesABoardTurnedAQuarterTurn
                     Cli.CalibrateGroundNamesAResolutionMismatch
                     Cli.CalibrateGroundNamesTheImageWithoutABoard
                     Cli.CalibrateGroundRefusesCollinearPoints
                     Cli.CalibrateGroundFromFourFloorPoints
                     Cli.CalibrateGroundRefusesPointsThatDisagreeWithTheCamera
                     PROPERTIES FIXTURES_REQUIRED "calib_views;calib_camera")
set_tests_properties(Cli.CalibrateGroundFromTheFloorBoardUpdatesTheRobotFile
                     PROPERTIES FIXTURES_SETUP calib_mount)

# What the CLI wrote, against the renderer's truth (needs the runs above).
add_executable(ge_calibration_check_tests calibration_check_test.cpp)
target_link_libraries(ge_calibration_check_tests PRIVATE ge_config ge_chessboard_views gmock
                      gtest_main ge_warnings)
target_compile_definitions(ge_calibration_check_tests PRIVATE GE_CALIB_DIR="${GE_CALIB_DIR}")
add_test(NAME Cli.CalibrationRecoversTheSimulatorsCamera COMMAND ge_calibration_check_tests)
set_tests_properties(Cli.CalibrationRecoversTheSimulatorsCamera PROPERTIES LABELS "app"
                     FIXTURES_REQUIRED "calib_views;calib_camera;calib_mount")
