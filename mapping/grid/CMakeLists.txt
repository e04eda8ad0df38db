# The scrolling map grid (DESIGN.md section 6; paper section 4) beside the shared north-up cost
# view. Header-only: the grid is a template over the cell type and the map side.
traverse_add_library(traverse_scrolling_grid)
