# Host-only simulator (DESIGN.md section 8): world, vehicle dynamics and sensors speaking the real
# vehicle protocols. Each subfolder with a CMakeLists.txt is one module.
traverse_add_subdirectories()
