# `ftsim report` end to end: a small campaign (tests/campaign/tiny.yaml, with
# more upsets per traverse: with these trial seeds a dmr-temporal traverse
# leaves its golden run and changes an arc, so all seven parts and all seven
# figures are drawn, the GESTALT picture included), the report
# built from its database, then a headless browser (Debian's chromium, from
# scripts/install-deps.sh) loads index.html — every image loaded, no console
# error, no broken link, no script, a screenshot in the build tree — and
# report.md is rendered (python3-markdown) and checked the same way. The
# browser check's own self-test shows it fails on each kind of breakage.
find_program(FTSIM_REPORT_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FTSIM_REPORT_PYTHON)
  find_program(FTSIM_REPORT_PYTHON python3)
endif()
set(report_dir ${CMAKE_BINARY_DIR}/report-test)
add_test(NAME report.campaign
  COMMAND sh -c "rm -rf '${report_dir}' && mkdir -p '${report_dir}' && \
    '$<TARGET_FILE:ftsim>' campaign --config tests/campaign/tiny.yaml --db '${report_dir}/tiny.sqlite' \
    --out-dir '${report_dir}/summary' --set campaign.acceleration=20000 --set campaign.traverse-trials=2 --set campaign.job-trials=3 --json > /dev/null"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(report.campaign PROPERTIES FIXTURES_SETUP report_db)
add_test(NAME report.build
  COMMAND $<TARGET_FILE:ftsim> report --db ${report_dir}/tiny.sqlite --out-dir ${report_dir}/report --json
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(report.build PROPERTIES FIXTURES_REQUIRED report_db FIXTURES_SETUP report_out
  PASS_REGULAR_EXPRESSION "\"record\":\"report\"")
add_test(NAME report.browser_check
  COMMAND ${FTSIM_REPORT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py
          ${report_dir}/report/index.html --screenshot ${report_dir}/screenshot.png
          --min-images 7 --no-script)
set_tests_properties(report.browser_check PROPERTIES FIXTURES_REQUIRED report_out)
add_test(NAME report.markdown_check
  COMMAND ${FTSIM_REPORT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/markdown_check.py
          ${report_dir}/report/report.md ${report_dir}/report_md.html --min-images 7)
set_tests_properties(report.markdown_check PROPERTIES FIXTURES_REQUIRED report_out)
add_test(NAME report.browser_check_fails_on_breakage
  COMMAND ${FTSIM_REPORT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_check_selftest.py
          ${CMAKE_BINARY_DIR}/report-selftest)
