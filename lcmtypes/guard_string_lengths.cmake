# cmake -DDIR=<folder of the generated .hpp files> -P guard_string_lengths.cmake
# LCM 1.3.1's generated C++ decoder of a string field checks only that its
# length field is not larger than what is left, then copies length - 1 bytes:
# a length of 0 or below threw std::length_error, and INT32_MIN overflowed
# to a copy of 2 GiB past the datagram (both found by fuzzing). This adds the
# missing lower bound to every string field of the generated headers, so
# that such a message does not decode, like any other malformed one.
file(GLOB headers ${DIR}/*.hpp)
foreach(f ${headers})
  file(READ ${f} text)
  string(REGEX REPLACE "if\\((__[A-Za-z0-9_]+_len__) > maxlen - pos\\) return -1;"
         "if(\\1 < 1 || \\1 > maxlen - pos) return -1;" guarded "${text}")
  if(text MATCHES "\\.assign\\(" AND guarded STREQUAL text)
    message(FATAL_ERROR "${f}: string fields without the length check this script expects "
                        "(has lcm-gen changed?)")
  endif()
  if(NOT guarded STREQUAL text)
    file(WRITE ${f} "${guarded}")
  endif()
endforeach()
