# The vehicle boundary (DESIGN.md section 5): can/, serial/, imu/, udp/, vehicle/ (the protocol as
# data). Each subfolder with a CMakeLists.txt is one driver.
traverse_add_subdirectories()
