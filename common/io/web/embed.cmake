# cmake -DIN=file -DOUT=file.cpp -DSYMBOL=name -P embed.cmake: the file as a C++ string.
file(READ ${IN} content HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," content "${content}")
file(WRITE ${OUT} "// Generated from ${IN} by embed.cmake; do not edit.\n"
  "extern const char ${SYMBOL}[];\nconst char ${SYMBOL}[] = {${content} 0};\n")
