foreach(t random error config record_io archive checksum file_system summary)
  lans_add_test(test_core_${t} SOURCES test_${t}.cpp)
endforeach()
