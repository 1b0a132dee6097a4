cmake_minimum_required(VERSION 3.25)
# Writes the git revision into a generated source at every build; configure_file leaves
# the file untouched when the revision has not changed, so nothing rebuilds needlessly.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE REV OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE DIRTY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT REV)
  set(REV "unknown")
elseif(DIRTY)
  set(REV "${REV}-dirty")
endif()
file(WRITE ${OUT}.in "#include \"common/version.h\"\nnamespace ssv {\nconst char* git_revision() { return \"@REV@\"; }\nconst char* project_version() { return \"${VERSION}\"; }\n}  // namespace ssv\n")
configure_file(${OUT}.in ${OUT} @ONLY)
