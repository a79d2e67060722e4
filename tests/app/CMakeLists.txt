ftsim_test(test_app_config
  SOURCES
    test_config.cpp
    test_cli.cpp
    test_cmd_inject.cpp
    test_cmd_campaign.cpp
    test_cmd_report.cpp
  DEPS ftsim::app)
add_dependencies(test_app_config ftsim-coproc ftsim-coproc-fi)
# End-to-end runs of the real binary (pipes and exit codes).
set(navcam ${PROJECT_SOURCE_DIR}/data/mars/NRB_701383954RAS_F0933408NCAM00200M1.cahvor)
add_test(NAME cli.camera_project_pipe
  COMMAND sh -c "printf '3.953083 0.737269 0\\n0.95 0.74 -10\\n' | $<TARGET_FILE:ftsim> camera project --model ${navcam}")
set_tests_properties(cli.camera_project_pipe PROPERTIES
  PASS_REGULAR_EXPRESSION "^[0-9.]+ [0-9.]+\nnan nan\n$")
add_test(NAME cli.camera_unproject_pipe
  COMMAND sh -c "printf '512 512\\n' | $<TARGET_FILE:ftsim> camera unproject --model ${navcam}")
set_tests_properties(cli.camera_unproject_pipe PROPERTIES
  PASS_REGULAR_EXPRESSION "^0.9530830+[0-9]* 0.73726[0-9]+ -1.83989 0.6[0-9]+ -0.1[0-9]+ 0.7[0-9]+\n$")
add_test(NAME cli.camera_project_bad_line_exits_2
  COMMAND sh -c "printf '1 2 3\\n1 2\\n' | $<TARGET_FILE:ftsim> camera project --model ${navcam}; test $? -eq 2")
add_test(NAME cli.main_job_default_config
  COMMAND $<TARGET_FILE:ftsim> camera check --config ${PROJECT_SOURCE_DIR}/configs/default.yaml
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.main_job_default_config PROPERTIES PASS_REGULAR_EXPRESSION "result +PASS")
