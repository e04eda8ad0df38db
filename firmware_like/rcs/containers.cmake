# Fixed-capacity containers (DESIGN.md section 3): StaticVector, SpscRing, OverwriteRing,
# FixedPool. Header-only; nothing here allocates after construction.
traverse_add_library(traverse_rcs_containers)
list(APPEND TRAVERSE_RCS_PARTS traverse_rcs_containers)
