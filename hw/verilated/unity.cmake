# Writes OUT: one source file that includes every C++ file Verilator wrote into DIR, so that the
# build needs no list of the generated names (they carry hashes).
file(GLOB sources RELATIVE ${DIR} ${DIR}/Vrheosim_element_circuit*.cpp)
list(SORT sources)
set(text "// Generated: the verilated element circuit's sources as one compilation unit.\n")
foreach(s IN LISTS sources)
  string(APPEND text "#include \"${s}\"\n")
endforeach()
file(WRITE ${OUT} "${text}")
