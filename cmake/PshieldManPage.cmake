# Generates pshield.1 (a man page) and a bash completion script from the
# CLI's own --help, so neither can drift from the options
# (cmake -DPSHIELD=... -DVERSION=... -DMAN=... -DCOMPLETION=... -P PshieldManPage.cmake).

function(help_of out)
  execute_process(COMMAND ${PSHIELD} ${ARGN} --help OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${PSHIELD} ${ARGN} --help exited ${rc}")
  endif()
  # The usage line names the binary by the path it was run with.
  string(REGEX REPLACE "Usage: [^ \n]*pshield" "Usage: pshield" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

# The names listed under "Subcommands:" in a help text.
function(subcommands_of out text)
  set(names "")
  set(in 0)
  string(REPLACE "\n" ";" lines "${text}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^Subcommands:")
      set(in 1)
    elseif(in AND line MATCHES "^  ([a-z0-9][a-z0-9-]*) ")
      list(APPEND names "${CMAKE_MATCH_1}")
    elseif(in AND NOT line MATCHES "^ ")
      set(in 0)
    endif()
  endforeach()
  set(${out} "${names}" PARENT_SCOPE)
endfunction()

# The long and short option names in a help text ("  -o,--output TEXT").
function(options_of out text)
  set(names "")
  string(REPLACE "\n" ";" lines "${text}")
  foreach(line IN LISTS lines)
    if(line MATCHES "^  (-[-a-zA-Z0-9,]+)")
      string(REPLACE "," ";" flags "${CMAKE_MATCH_1}")
      list(APPEND names ${flags})
    endif()
  endforeach()
  set(${out} "${names}" PARENT_SCOPE)
endfunction()

# roff: backslashes escaped, a leading dot or quote made literal.
function(roff out text)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${out} "${text}" PARENT_SCOPE)
endfunction()

help_of(top)
subcommands_of(subs "${top}")
if(NOT subs)
  message(FATAL_ERROR "no subcommands found in pshield --help")
endif()

string(TIMESTAMP date "%Y-%m-%d" UTC)  # honours SOURCE_DATE_EPOCH, for reproducible packages
set(man ".TH PSHIELD 1 \"${date}\" \"pshield ${VERSION}\" \"User Commands\"\n")
string(APPEND man ".SH NAME\npshield \\- certified decentralized shields for multi-agent grid worlds\n")
string(APPEND man ".SH SYNOPSIS\n.B pshield\n.I subcommand\n[\\fIoptions\\fR] [\\fIfiles\\fR]\n.br\n.B pshield\n\\-\\-version | \\-\\-help\n")
string(APPEND man ".SH DESCRIPTION\n")
roff(top_roff "${top}")
string(APPEND man ".nf\n${top_roff}.fi\n")
string(APPEND man ".SH SUBCOMMANDS\n")
set(completion_cases "")
foreach(sub IN LISTS subs)
  help_of(text ${sub})
  roff(text_roff "${text}")
  string(APPEND man ".SS ${sub}\n.nf\n${text_roff}.fi\n")
  options_of(opts "${text}")
  subcommands_of(nested "${text}")
  foreach(n IN LISTS nested)
    help_of(ntext ${sub} ${n})
    roff(ntext_roff "${ntext}")
    string(APPEND man ".SS \"${sub} ${n}\"\n.nf\n${ntext_roff}.fi\n")
    options_of(nopts "${ntext}")
    list(JOIN nopts " " nopts_text)
    string(APPEND completion_cases "    \"${sub} ${n}\") words=\"${nopts_text}\" ;;\n")
  endforeach()
  list(JOIN opts " " opts_text)
  list(JOIN nested " " nested_text)
  string(APPEND completion_cases "    \"${sub}\") words=\"${nested_text} ${opts_text}\" ;;\n")
endforeach()
string(APPEND man ".SH EXIT STATUS\n0 certified, right or done; 1 violated or wrong; 2 bad input (an error id such as pshield.scenario.E012 names the file and field); 3 a limit hit or inconclusive; 4 internal error.\n")
string(APPEND man ".SH ENVIRONMENT\n.TP\n.B PSHIELD_MAP_PATH\nFolders (separated by :) searched for map and .scen files that scenarios name, after the scenario's own folder and \\-\\-map\\-path.\n.TP\n.B NO_COLOR\nWhen set, no colour on a terminal.\n")
string(APPEND man ".SH FILES\nThe JSON Schemas of the formats and the shipped examples are installed under share/pshield.\n")
string(APPEND man ".SH SEE ALSO\nspin(1)\n")
file(WRITE "${MAN}" "${man}")

list(JOIN subs " " subs_text)
file(WRITE "${COMPLETION}" "# bash completion for pshield, generated from its --help
_pshield() {
  local cur=\${COMP_WORDS[COMP_CWORD]} words key
  if [ \"\$COMP_CWORD\" -eq 1 ]; then
    COMPREPLY=(\$(compgen -W \"${subs_text} --help --version\" -- \"\$cur\"))
    return
  fi
  key=\${COMP_WORDS[1]}
  if [ \"\$COMP_CWORD\" -ge 3 ] && [ \"\$key\" = experiment ]; then key=\"experiment \${COMP_WORDS[2]}\"; fi
  case \"\$key\" in
${completion_cases}    *) words=\"\" ;;
  esac
  if [[ \"\$cur\" == -* ]] || { [ \"\$key\" = experiment ] && [ \"\$COMP_CWORD\" -eq 2 ]; }; then
    COMPREPLY=(\$(compgen -W \"\$words\" -- \"\$cur\"))
  else
    COMPREPLY=(\$(compgen -f -- \"\$cur\"))
  fi
}
complete -o filenames -F _pshield pshield
")
