# Checks that a docs page shows an example file as the file is (cmake -P), so the
# documented program is the one that is built and run. Arguments: -DDOC=file -DEXAMPLE=file.
file(READ ${DOC} doc)
file(READ ${EXAMPLE} example)
string(FIND "${doc}" "```cpp\n${example}```" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${DOC} does not show ${EXAMPLE} verbatim in a ```cpp block; copy it again")
endif()
