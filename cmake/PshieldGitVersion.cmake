# Writes the commit pshield is built from into a header, run at every build
# (cmake -DSOURCE_DIR=... -DOUTPUT=... -P PshieldGitVersion.cmake). The file
# is only rewritten when the commit changes, so only the one translation unit
# that includes it (cli/version.cpp) is rebuilt. Outside a git checkout, or
# without git, the commit is "unknown".
set(commit "unknown")
set(modified 0)
find_program(GIT_EXECUTABLE git)
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} -C "${SOURCE_DIR}" rev-parse --verify HEAD
                  OUTPUT_VARIABLE head RESULT_VARIABLE rc ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  # Only the checkout pshield's sources are in, not one around them.
  execute_process(COMMAND ${GIT_EXECUTABLE} -C "${SOURCE_DIR}" rev-parse --show-toplevel
                  OUTPUT_VARIABLE top RESULT_VARIABLE rc_top ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(rc EQUAL 0 AND rc_top EQUAL 0 AND head MATCHES "^[0-9a-f]+$")
    file(REAL_PATH "${top}" top_real)
    file(REAL_PATH "${SOURCE_DIR}" source_real)
    if(top_real STREQUAL source_real)
      set(commit "${head}")
      execute_process(COMMAND ${GIT_EXECUTABLE} -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                      OUTPUT_VARIABLE changes RESULT_VARIABLE rc_status ERROR_QUIET)
      if(rc_status EQUAL 0 AND NOT changes STREQUAL "")
        set(modified 1)
      endif()
    endif()
  endif()
endif()
set(text "#pragma once\n#define PSHIELD_GIT_COMMIT \"${commit}\"\n#define PSHIELD_GIT_MODIFIED ${modified}\n")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
else()
  set(old "")
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUTPUT}" "${text}")
endif()
