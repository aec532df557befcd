# Writes OUT (a .cpp) holding the text of every IDL file, so programs can read the
# project's types at run time (participants/lib/base/idl_schema.hpp). Called from idl/.
set(body "")
foreach(idl ${IDL_FILES})
  file(READ ${IDL_ROOT}/${idl} text)
  string(APPEND body "    {\"${idl}\", R\"vlrr_idl(${text})vlrr_idl\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from idl/ by cmake/embed_idl.cmake; do not edit.\n#include <utility>\n#include <vector>\n\nnamespace vlrr::idl {\nconst std::vector<std::pair<const char*, const char*>>& embedded_idl_files() {\n  static const std::vector<std::pair<const char*, const char*>> files = {\n${body}  };\n  return files;\n}\n}  // namespace vlrr::idl\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
file(REMOVE ${OUT}.tmp)
