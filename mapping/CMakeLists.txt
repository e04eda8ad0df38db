# World modelling (DESIGN.md section 6; paper section 4): the scrolling grid, map cells and fusion,
# WM1 and WM2, pose estimation and map memory. Each subfolder with a CMakeLists.txt is one module.
traverse_add_subdirectories()
