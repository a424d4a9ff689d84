vehaero_add_test(test_io_cgns SOURCES test_cgns.cpp RANKS 1 2)
# The tests build and inspect CGNS files with the raw mid-level library, independently of io.
target_link_libraries(test_io_cgns PRIVATE CGNS::cgns)
vehaero_add_test(test_io_cgns_part SOURCES test_cgns_part.cpp RANKS 1 2)
target_link_libraries(test_io_cgns_part PRIVATE CGNS::cgns)
